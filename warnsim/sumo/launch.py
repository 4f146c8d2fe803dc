"""Starting SUMO: the binaries, the output options, and a ``sumo`` process driven over
TraCI (:func:`launch_traci`), with the errors libsumo and TraCI raise and how a lost process
ended, in words."""

from __future__ import annotations

import contextlib
import io
import os
import shutil
import signal
import subprocess
from pathlib import Path
from typing import Any

import libsumo

from warnsim.scene import EGO

BACKENDS = ("libsumo", "traci")
SUMO_OUTPUTS = ("fcd", "ssm", "collision")
"""SUMO's own outputs an episode can write (``--sumo-output``)."""
WARNING_COLOURS = {"none": (255, 255, 0, 255), "text": (255, 255, 255, 255),
                   "voice": (0, 160, 255, 255), "alarm": (255, 0, 0, 255),
                   "takeover": (255, 0, 255, 255)}
"""The ego's colour in sumo-gui after each warning (yellow: none yet)."""


def sumo_binary(gui: bool = False) -> str:
    """The ``sumo`` (or ``sumo-gui``) executable: the ``eclipse-sumo`` package's, else the
    one on ``PATH``; none is a :class:`SumoError` saying how to install it."""
    name = "sumo-gui" if gui else "sumo"
    try:
        import sumo as sumo_pkg  # the eclipse-sumo wheel

        path = Path(sumo_pkg.SUMO_HOME) / "bin" / name
        if path.is_file():
            return str(path)
    except ImportError:
        pass
    found = shutil.which(name)
    if found is None:
        raise SumoError(f"--backend traci needs the {name} binary: pip install "
                        "'warnsim[gui]' (the eclipse-sumo package) or put SUMO's bin on PATH")
    return found


def sumo_output_args(outputs: dict[str, str]) -> list[str]:
    """SUMO's command-line options for ``{kind: file}`` (kinds of :data:`SUMO_OUTPUTS`): FCD
    trajectories of every vehicle, the SSM device on the ego (TTC, DRAC, PET with SUMO's
    default thresholds), the collision log. A relative file is made absolute here (from the
    working directory): SUMO would read the SSM device's relative to the SUMO
    configuration's folder."""
    args: list[str] = ["--precision", "6"] if outputs else []  # mm, not SUMO's default cm
    for kind, file in outputs.items():
        path = os.path.abspath(file)
        if kind == "fcd":
            args += ["--fcd-output", path]
        elif kind == "ssm":
            args += ["--device.ssm.explicit", EGO, "--device.ssm.file", path,
                     "--device.ssm.measures", "TTC DRAC PET", "--device.ssm.trajectories",
                     "true"]
        elif kind == "collision":
            args += ["--collision-output", path]
        else:
            raise ValueError(f"unknown SUMO output {kind!r}; allowed: {', '.join(SUMO_OUTPUTS)}")
    return args


class SumoError(RuntimeError):
    """SUMO could not start or refused a scenario; the message says which file and why."""


def traci_errors() -> tuple[type[BaseException], ...]:
    """The exceptions libsumo and TraCI raise for a refused command or a lost simulation.

    libsumo replaces ``traci.exceptions.TraCIException`` by its own class when it is
    imported, but TraCI's connection raises the class it imported before that: both."""
    import traci
    import traci.connection

    return (libsumo.TraCIException, libsumo.FatalTraCIError, traci.exceptions.TraCIException,
            traci.exceptions.FatalTraCIError, traci.connection.TraCIException,
            traci.connection.FatalTraCIError)


def command_errors() -> tuple[type[BaseException], ...]:
    """:func:`traci_errors` and a broken connection: what a refused or lost command raises."""
    return (*traci_errors(), ConnectionError)


def lost_errors() -> tuple[type[BaseException], ...]:
    """What a TraCI call raises when the SUMO process is gone: TraCI's fatal error (the
    connection closed by SUMO), or the socket's own (a broken pipe, a reset connection)."""
    import traci.connection

    return (traci.connection.FatalTraCIError, traci.exceptions.FatalTraCIError,
            ConnectionError)


def how_it_ended(proc: subprocess.Popen[bytes], wait_s: float = 5.0) -> tuple[str, str]:
    """How a ``sumo`` process ended, in words (its exit status or signal), and what it wrote
    on stderr, on one line."""
    try:
        code = proc.wait(timeout=wait_s)
    except subprocess.TimeoutExpired:  # alive but lost to TraCI: not left behind
        proc.kill()
        proc.wait()
        return f"it still ran {wait_s:g} s after TraCI lost it, and was stopped", ""
    if code < 0:
        try:
            how = f"killed by signal {signal.Signals(-code).name}"
        except ValueError:
            how = f"killed by signal {-code}"
    else:
        how = f"exit status {code}"
    err = b""
    if proc.stderr is not None and not proc.stderr.closed:
        with contextlib.suppress(OSError, ValueError):
            err = proc.stderr.read()
    return how, " ".join(err.decode(errors="replace").split())


def launch_traci(args: list[str], source: str, gui: bool = False, gui_delay_ms: float = 100.0
                  ) -> tuple[Any, subprocess.Popen[bytes]]:
    """Start the ``sumo`` (``sumo-gui``) binary on a free port and connect to it: (the
    connection, the process). A process that ends before it connects, or cannot be started
    at all, is a :class:`SumoError` carrying what it wrote on stderr (sumo-gui's own "unable
    to open display", SUMO's error about a file)."""
    import sumolib
    import traci

    cmd = [sumo_binary(gui), *args[1:]]
    if gui:
        cmd += ["--start", "true", "--quit-on-end", "true", "--delay", repr(float(gui_delay_ms))]
    port = sumolib.miscutils.getFreeSocketPort()
    name = Path(cmd[0]).name
    tries, wait = 6000, 0.005  # about 30 s for SUMO to load and open its port (a loaded machine)
    try:
        proc = subprocess.Popen([*cmd, "--remote-port", str(port)], stdout=subprocess.DEVNULL,
                                stderr=subprocess.PIPE)
    except OSError as exc:
        raise SumoError(f"cannot start {cmd[0]}: {exc.strerror or exc}") from None
    try:
        with contextlib.redirect_stdout(io.StringIO()):  # traci prints every retry
            conn = traci.connect(port, numRetries=tries, proc=proc, waitBetweenRetries=wait,
                                 label=f"warnsim-{port}-{os.getpid()}")
    except traci_errors() as exc:
        if proc.poll() is None:  # it runs but never answered: not left behind
            proc.kill()
            proc.wait()
            if proc.stderr is not None:
                proc.stderr.close()
            raise SumoError(f"{name} did not accept a TraCI connection for {source} within "
                            f"{tries * wait:g} s; it was stopped") from None
        how, err = how_it_ended(proc)
        if proc.stderr is not None:
            proc.stderr.close()
        if gui:
            raise SumoError(f"{name} ended before TraCI could connect ({how}) for {source}"
                            + (f": {err}" if err else "")) from None
        raise SumoError(f"SUMO refused {source}: {err or f'{exc} ({how})'}") from None
    return conn, proc


class Connection:
    """A running SUMO simulation and the API that drives it: libsumo (SUMO in this process,
    one simulation per process) or TraCI (a ``sumo``/``sumo-gui`` process over a socket).
    Both expose the same TraCI API as :attr:`api` and give the same bytes; what differs --
    starting, closing, the process left to reap and how its loss is told -- is here, so the
    rest of the adapter does not branch on the backend."""

    def __init__(self, backend: str, api: Any, proc: subprocess.Popen[bytes] | None) -> None:
        self.backend = backend
        self.api = api
        self.proc = proc

    @classmethod
    def start(cls, backend: str, args: list[str], source: str, gui: bool = False,
              gui_delay_ms: float = 100.0) -> Connection:
        """SUMO started with ``args`` (``args[0]`` the program name); a refusal is a
        :class:`SumoError` naming ``source`` (the SUMO configuration)."""
        if cls.runs_in_process(backend):
            try:
                libsumo.start(args)
            except libsumo.TraCIException as exc:
                raise SumoError(f"SUMO refused {source}: {exc}") from None
            return cls(backend, libsumo, None)
        api, proc = launch_traci(args, source, gui, gui_delay_ms)
        return cls(backend, api, proc)

    @staticmethod
    def runs_in_process(backend: str) -> bool:
        """Whether ``backend`` runs SUMO inside this process (libsumo)."""
        return backend == "libsumo"

    @property
    def in_process(self) -> bool:
        """Whether SUMO runs inside this process (libsumo: at most one simulation)."""
        return self.proc is None

    def close(self) -> None:
        """Close the simulation (SUMO writes the ends of its outputs); over TraCI a lost
        process raises one of :func:`lost_errors`."""
        self.api.close()

    def reap(self) -> None:
        """Wait for a ``sumo`` process that was closed, and close its stderr."""
        if self.proc is not None:
            self.proc.wait()
            if self.proc.stderr is not None:
                self.proc.stderr.close()
