from __future__ import annotations

import numpy as np
import pytest

from warnsim.config import Config, load_config
from warnsim.driver import DriverModel
from warnsim.modes import ModeSpace
from warnsim.transition import TransitionModel

STEP = 0.1


@pytest.fixture(scope="session")
def cfg() -> Config:
    return load_config()


@pytest.fixture(scope="session")
def model(cfg: Config) -> DriverModel:
    return DriverModel.from_config(cfg, v_desire=11.0, step_length=STEP)


@pytest.fixture(scope="session")
def space() -> ModeSpace:
    return ModeSpace(T_D_steps=10, T_R_steps=10)


@pytest.fixture(scope="session")
def transition(cfg: Config, space: ModeSpace) -> TransitionModel:
    return TransitionModel(cfg.transition, space)


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(12345)
