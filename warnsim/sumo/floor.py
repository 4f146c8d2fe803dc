"""SUMO alone, the floors ``warnsim bench episode`` measures warnsim's episodes against: a
process of its own (libsumo runs one simulation per process, and the benchmark's process
keeps the episodes' shared one) that runs the same episode in SUMO with no Python logic,
once per request, so that a floor's run can be timed between two warnsim episodes."""

from __future__ import annotations

import time
from typing import Any


class BareSumo:
    """The bare-SUMO floor in a process of its own (libsumo runs one simulation per process,
    and this one is kept by the episodes): ``run()`` times one start, ``steps`` steps and
    close there, so that a bare episode can be measured between two warnsim episodes.
    ``sim_time`` is SUMO's clock at the last close: the floor ran the steps it claims."""

    def __init__(self, args: list[str], steps: int,
                 vehicles: tuple[tuple[str, str, str, str, str, str], ...] | None = None
                 ) -> None:
        import multiprocessing

        ctx = multiprocessing.get_context("spawn")
        self._conn, child = ctx.Pipe()
        target, extra = (_bare_worker, ()) if vehicles is None else (_steps_worker, (vehicles,))
        self._proc = ctx.Process(target=target, args=(child, args, steps, *extra), daemon=True)
        self._proc.start()

    sim_time: float = float("nan")

    def run(self) -> float:
        self._conn.send("run")
        elapsed, self.sim_time = self._conn.recv()
        return float(elapsed)

    def __enter__(self) -> BareSumo:
        return self

    def __exit__(self, *exc: object) -> None:
        self._conn.send("stop")
        self._proc.join(timeout=30)


def _bare_worker(conn: Any, args: list[str], steps: int) -> None:
    import libsumo

    while conn.recv() == "run":
        t0 = time.perf_counter()
        libsumo.start(args)
        for _ in range(steps):
            libsumo.simulationStep()
        sim_time = libsumo.simulation.getTime()
        libsumo.close()
        conn.send((time.perf_counter() - t0, sim_time))


def _steps_worker(conn: Any, args: list[str], steps: int,
                  vehicles: tuple[tuple[str, str, str, str, str, str], ...]) -> None:
    """SUMO's own share of an episode in a shared simulation, as warnsim's episodes run in
    one (:class:`warnsim.sumo.shared.SharedSimulation`): SUMO started once, then each run
    adds the episode's vehicles (id, route, type, lane, position, speed), steps ``steps``
    times (the insertion step first) and removes them -- no start, no Python logic."""
    import libsumo

    libsumo.start(args)
    while conn.recv() == "run":
        t0 = time.perf_counter()
        for vid, route, vtype, lane, pos, speed in vehicles:
            libsumo.vehicle.add(vid, route, vtype, depart="now", departLane=lane,
                                departPos=pos, departSpeed=speed)
        start = libsumo.simulation.getTime()
        libsumo.simulationStep()  # the insertion step
        if libsumo.vehicle.getIDCount() != len(vehicles):
            raise RuntimeError(f"SUMO inserted {libsumo.vehicle.getIDCount()} of "
                               f"{len(vehicles)} vehicles")
        for _ in range(steps - 1):
            libsumo.simulationStep()
        ran = libsumo.simulation.getTime() - start
        for vid, *_ in vehicles:
            libsumo.vehicle.remove(vid)
        libsumo.simulationStep()  # the removal
        conn.send((time.perf_counter() - t0, ran))
    libsumo.close()
