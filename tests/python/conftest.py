"""Shared pytest fixtures: a fixed-seed generator (tests never seed from the clock)."""

import matplotlib

matplotlib.use("Agg")

import numpy as np
import pytest


@pytest.fixture
def rng():
    return np.random.default_rng(20261214)


def random_rotation(rng, max_angle=np.pi):
    """A rotation with a uniformly random axis and an angle uniform in [0, max_angle]."""
    from auvtrack import so3

    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    return so3.exp(rng.uniform(0.0, max_angle) * axis)
