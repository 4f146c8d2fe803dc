"""The ``warnsim`` command line. ``main(args)`` is callable from tests."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from warnsim.config import ConfigError, dump_yaml, load_config, parse_override


class UsageError(Exception):
    """A bad command-line input: one line on stderr, exit status 2."""


def _overrides(items: Sequence[str] | None) -> dict:
    out = {}
    for item in items or []:
        key, value = parse_override(item)
        out[key] = value
    return out


def _cmd_config(ns: argparse.Namespace) -> int:
    cfg = load_config(ns.config, _overrides(ns.set))
    sys.stdout.write(dump_yaml(cfg))
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="warnsim", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("config", help="print the resolved configuration as YAML")
    p.add_argument("--config", help="configuration YAML (default: the built-in defaults)")
    p.add_argument("--set", action="append", metavar="KEY=VALUE",
                   help="override a configuration value by dotted path (repeatable)")
    p.set_defaults(func=_cmd_config)
    return parser


def main(args: Sequence[str] | None = None) -> int:
    """Run one ``warnsim`` command; returns the exit status."""
    parser = build_parser()
    ns = parser.parse_args(args)
    try:
        return int(ns.func(ns))
    except (ConfigError, UsageError) as exc:
        print(f"warnsim: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
