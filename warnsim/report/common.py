"""What the three reports (summary, protocols, robustness) share: the 95 % normal quantile,
how a grid value reads and how a grid cell is matched. Imported by each report, importing
none (so no report imports another's back)."""

from __future__ import annotations

import ast
from typing import Any

import numpy as np
import pandas as pd

Z95 = 1.959963984540054
"""The two-sided 95 % quantile of the standard normal."""


def label(value: object) -> str:
    """A short text for a grid value (a population mapping as ``normal(0.9, 0.15)``; a null
    value, NaN in the CSV, as ``null``)."""
    if value is None or str(value) in ("nan", "None", "<NA>"):  # NaN's text is "nan"
        return "null"
    text = str(value)
    try:
        v = ast.literal_eval(text)
    except (ValueError, SyntaxError):
        return text
    if isinstance(v, dict) and "dist" in v:
        d = v["dist"]
        first = {"normal": ("mean", "std"), "lognormal": ("median", "sigma"),
                 "uniform": ("low", "high"), "fixed": ("value",)}.get(d, ())
        return f"{d}({', '.join(f'{v[k]:g}' for k in first if k in v)})"
    return text


def same(column: pd.Series, value: Any) -> np.ndarray:
    """``column == value`` as a boolean array, with a null value (a grid's ``null``: NaN in
    the CSV) equal to itself."""
    if pd.isna(value):
        return column.isna().to_numpy()
    return (column == value).to_numpy()


def point_label(point: Any, grid_keys: list[str] | None = None) -> str:
    """A grid point as text, ``key = value, ...`` (a population as ``normal(0.9, 0.15)``);
    ``point`` is ``((key, value), ...)`` or the values of ``grid_keys`` in order."""
    pairs = zip(grid_keys, point, strict=True) if grid_keys is not None else point
    return ", ".join(f"{k} = {label(v)}" for k, v in pairs)


def md_table(headers: list[str], rows: list[list[str]]) -> str:
    """A Markdown table: a header row, the separator, one line per row (the cells as given)."""
    lines = ["| " + " | ".join(headers) + " |", "|" + "---|" * len(headers)]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(lines)
