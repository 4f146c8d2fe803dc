"""Scenarios: the schema of a ``scenario.yaml`` and of a protocol family, the placement of
the vehicles at t = 0 and its checks against the road, and the loader.

``spec`` (the dataclasses), ``script`` (triggers and manoeuvres), ``geometry`` (placements
and the geometry checks), ``families`` (protocol families and their cases) and ``loader``
(:func:`load_scenario`). The SUMO adapter (:mod:`warnsim.sumo`) reads the schema modules and
never this package's loader, which asks SUMO for a dry run of the traffic.
"""

from warnsim.scenario.families import (
    CASE_KINDS,
    CASE_SEP,
    Criteria,
    ProtocolCase,
    family_cases,
    is_family,
    split_case,
)
from warnsim.scenario.geometry import DEPART_LANES, Placement, check_geometry, placements
from warnsim.scenario.loader import load_scenario
from warnsim.scenario.script import MAX_SPEED, MAX_STEPS, Manoeuvre, Script, Trigger
from warnsim.scenario.spec import (
    Background,
    BackgroundSpec,
    DangerousSpec,
    DepartSpec,
    EgoSpec,
    FlowSpec,
    Scenario,
    ScriptedSpec,
    ScriptedVehicles,
    Traffic,
    VehicleType,
    VehicleTypes,
)

__all__ = [
    "CASE_KINDS", "CASE_SEP", "DEPART_LANES", "MAX_SPEED", "MAX_STEPS", "Background",
    "BackgroundSpec", "Criteria", "DangerousSpec", "DepartSpec", "EgoSpec", "FlowSpec",
    "Manoeuvre", "Placement", "ProtocolCase", "Scenario", "Script", "ScriptedSpec",
    "ScriptedVehicles", "Traffic", "Trigger", "VehicleType", "VehicleTypes", "check_geometry",
    "family_cases", "is_family", "load_scenario", "placements", "split_case",
]
