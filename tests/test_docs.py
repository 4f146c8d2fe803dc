"""The documentation names real things: every test the Twins table cites exists."""

from __future__ import annotations

import ast
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_every_test_the_twins_table_cites_exists() -> None:
    text = (ROOT / "docs" / "twins.md").read_text()
    cited: list[tuple[str, str | None]] = []
    for cell in re.findall(r"^\|[^|]*\|[^|]*\|[^|]*\|(.*)\|$", text, re.M)[2:]:
        module = None
        for m in re.finditer(r"`(tests/\w+\.py)?(?:::(\w+))?`", cell):
            module = m.group(1) or module
            cited.append((module, m.group(2)))
    assert len(cited) > 20
    for module, name in cited:
        assert module is not None and (ROOT / module).is_file(), module
        if name is not None:
            tree = ast.parse((ROOT / module).read_text())
            names = {n.name for n in tree.body if isinstance(n, ast.FunctionDef)}
            assert name in names, f"{module}::{name}"
