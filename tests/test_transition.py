"""Behaviour transition table: the shipped default and the rules the loader enforces."""

from __future__ import annotations

import copy

import numpy as np
import pytest

from warnsim.config import (
    ConfigError,
    TransitionTable,
    Where,
    build_config,
    load_default_transition,
)
from warnsim.modes import BLIND, SAFE, Kind, Mode, ModeSpace, brake
from warnsim.transition import TransitionModel
from warnsim.warning import WarningLevel


@pytest.fixture
def table_data() -> dict:
    return copy.deepcopy(load_default_transition().to_yaml())


def test_every_shipped_row_sums_to_one(space: ModeSpace) -> None:
    table = load_default_transition()
    for row, entries in table.rows:
        for w, dist in entries:
            assert sum(p for _, p in dist) == pytest.approx(1.0, abs=1e-12), (row, w)
    tm = TransitionModel(table, space)
    np.testing.assert_allclose(tm.matrices.sum(axis=-1), 1.0, atol=1e-12)


def test_rules_hold_on_the_shipped_matrices(transition: TransitionModel, space: ModeSpace) -> None:
    none, take = transition.matrices[WarningLevel.none], transition.matrices[WarningLevel.takeover]
    np.testing.assert_array_equal(none, np.eye(len(space)))
    fresh = space.index[space.fresh_brake()]
    assert np.all(take[:, fresh] == 1.0)
    safe = space.index[SAFE]
    for i, m in enumerate(space.modes):
        if m.kind is Kind.BRAKE:
            assert np.all(transition.matrices[:, i, safe] == 0.0)


def test_exact_distribution(transition: TransitionModel, space: ModeSpace) -> None:
    d = transition.distribution(BLIND, WarningLevel.alarm)
    assert d == pytest.approx({
        BLIND: 0.05,
        Mode(Kind.DELAY, 10, Kind.BLIND, Kind.SAFE): 0.55,
        Mode(Kind.DELAY, 10, Kind.BLIND, Kind.BRAKE): 0.40,
    })
    # DELAY and BRAKE keep their clocks under a warning, and take-over restarts the brake
    mid = Mode(Kind.DELAY, 4, Kind.BLIND, Kind.SAFE)
    assert transition.distribution(mid, WarningLevel.alarm) == {mid: 1.0}
    assert transition.distribution(brake(3), WarningLevel.takeover) == {brake(10): 1.0}
    assert transition.distribution(SAFE, WarningLevel.text) == {SAFE: 1.0}


def test_prediction_keeps_a_probability_vector(transition: TransitionModel,
                                               space: ModeSpace) -> None:
    b = np.zeros(len(space))
    b[space.index[BLIND]] = b[space.index[SAFE]] = 0.5
    for w in WarningLevel:
        assert transition.predict(b, w).sum() == pytest.approx(1.0)


def reject(data: dict, match: str) -> str:
    with pytest.raises(ConfigError, match=match) as info:
        TransitionTable.from_yaml(data, Where("table.yaml", "transition"))
    return str(info.value)


def test_row_not_summing_to_one_is_rejected(table_data: dict) -> None:
    table_data["BLIND"]["voice"]["UNCHANGED"] = 0.3
    msg = reject(table_data, "sum to 1")
    assert msg.startswith("table.yaml: transition.BLIND.voice:")


def test_takeover_must_brake(table_data: dict) -> None:
    table_data["SAFE"]["takeover"] = {"SAFE": 1.0}
    msg = reject(table_data, "takeover")
    assert "transition.SAFE.takeover" in msg and "BRAKE" in msg


def test_none_must_leave_the_mode_unchanged(table_data: dict) -> None:
    table_data["BLIND"]["none"] = {"BLIND": 0.9, "DELAY(BLIND->SAFE)": 0.1}
    msg = reject(table_data, "unchanged")
    assert "transition.BLIND.none" in msg


def test_no_warning_turns_brake_into_safe(table_data: dict) -> None:
    table_data["BRAKE"]["alarm"] = {"SAFE": 1.0}
    msg = reject(table_data, "never turns BRAKE into SAFE")
    assert "transition.BRAKE.alarm.SAFE" in msg


def test_a_warning_never_blinds_a_safe_driver(table_data: dict) -> None:
    table_data["SAFE"]["text"] = {"BLIND": 1.0}
    reject(table_data, "transition.SAFE.text.BLIND: rule broken")


def test_unknown_names_are_rejected(table_data: dict) -> None:
    bad = copy.deepcopy(table_data)
    bad["BLIND"]["beep"] = {"BLIND": 1.0}
    reject(bad, r"transition.BLIND.beep: unknown warning; allowed: none, text")
    bad = copy.deepcopy(table_data)
    bad["SLEEPY"] = {}
    reject(bad, r"transition.SLEEPY: unknown row")
    bad = copy.deepcopy(table_data)
    bad["BLIND"]["text"] = {"DELAY(BLIND->NAP)": 1.0}
    reject(bad, r"unknown target")
    bad = copy.deepcopy(table_data)
    bad["BLIND"]["text"] = {"BLIND": 1.5, "SAFE": -0.5}
    reject(bad, r"probability must be a number in \[0, 1\]")


def test_missing_required_entries_and_optional_rows(table_data: dict) -> None:
    bad = copy.deepcopy(table_data)
    del bad["BLIND"]["alarm"]
    reject(bad, r"transition.BLIND.alarm: required")
    minimal = {r: {w: table_data[r][w] for w in ("text", "voice", "alarm")}
               for r in ("BLIND", "SAFE")}
    assert TransitionTable.from_yaml(minimal, Where("t", "transition")) == \
        load_default_transition()


def test_table_errors_come_through_the_config_loader(table_data: dict) -> None:
    table_data["BLIND"]["text"] = {"BLIND": 0.5}
    with pytest.raises(ConfigError, match=r"^exp.yaml: transition.BLIND.text: rule broken"):
        build_config({"transition": table_data}, "exp.yaml")


def test_shipped_table_encodes_the_orderings_its_file_claims(transition: TransitionModel
                                                             ) -> None:
    """The file's comment claims what its numbers encode: a more salient warning is noticed
    more often (Lee et al. 2002; Scott & Gray 2008), startles an attentive driver into a
    reflex brake more often (Wu & Boyle 2021), and a take-over brakes at once. Checked on
    the table as the loader builds it, not on the file's text."""
    from pathlib import Path

    import warnsim

    levels = [WarningLevel.none, WarningLevel.text, WarningLevel.voice, WarningLevel.alarm]
    noticed = [1.0 - transition.distribution(BLIND, w).get(BLIND, 0.0) for w in levels]
    assert noticed[0] == 0.0 and noticed == sorted(noticed) and len(set(noticed)) == 4
    startled = [sum(p for m, p in transition.distribution(SAFE, w).items()
                    if m.kind is Kind.BRAKE or (m.kind is Kind.DELAY and m.after is Kind.BRAKE))
                for w in levels]
    assert startled[:2] == [0.0, 0.0] and startled[1] < startled[2] < startled[3]
    for mode in (BLIND, SAFE, brake(3), Mode(Kind.DELAY, 4, Kind.BLIND, Kind.SAFE)):
        out = transition.distribution(mode, WarningLevel.takeover)
        assert len(out) == 1 and next(iter(out)).kind is Kind.BRAKE
    text = (Path(warnsim.__file__).parent / "data" / "transition_default.yaml").read_text()
    assert "ILLUSTRATIVE" in text  # and it says what it is
