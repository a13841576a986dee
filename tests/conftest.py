"""Shared fixtures: real MuJoCo worlds, never mocks."""

import dataclasses

import numpy as np
import pytest

from soccer.config import GameConfig, Noise
from soccer.env import SoccerEnv
from soccer.roster import Roster
from soccer.world import World


def make_world(left=1, right=0, noise=None, seed=0, **kwargs) -> World:
    cfg = GameConfig.draw(seed, field_size=(105.0, 68.0), ball_mass=0.43, **kwargs)
    if noise is not None:
        cfg = dataclasses.replace(cfg, noise=noise)
    return World(cfg, Roster.full(left, right), np.random.default_rng(seed))


def make_env(left=1, right=0, noise=None, seed=0, rules=True, **kwargs) -> SoccerEnv:
    cfg = GameConfig.draw(seed, field_size=(105.0, 68.0), ball_mass=0.43, rules=rules, **kwargs)
    if noise is not None:
        cfg = dataclasses.replace(cfg, noise=noise)
    return SoccerEnv(cfg, Roster.full(left, right))


def std_within(samples, sigma, k=3.0) -> tuple[bool, float, float]:
    """Whether the sample standard deviation is within k standard errors of sigma.
    For normal samples the standard error of s is sigma / sqrt(2 (n - 1))."""
    samples = np.asarray(samples, float)
    s = samples.std(ddof=1)
    se = sigma / np.sqrt(2 * (len(samples) - 1))
    return abs(s - sigma) <= k * se, s, se


@pytest.fixture
def quiet_world():
    return make_world(noise=Noise.off())
