"""The warning set W of paper section III-B, in order of severity."""

from __future__ import annotations

from enum import IntEnum


class WarningLevel(IntEnum):
    """A warning; the integer order is the order of severity."""

    none = 0
    text = 1
    voice = 2
    alarm = 3
    takeover = 4

    @classmethod
    def parse(cls, name: str) -> WarningLevel:
        try:
            return cls[name]
        except KeyError:
            raise ValueError(
                f"unknown warning {name!r}; allowed: {', '.join(WARNINGS)}"
            ) from None


WARNINGS: tuple[str, ...] = tuple(w.name for w in WarningLevel)
"""Warning names as they appear in YAML and CSV: none, text, voice, alarm, takeover."""
