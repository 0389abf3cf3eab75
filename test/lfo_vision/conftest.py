"""A rendered maze and a tracker configured as config/maze/vision.yaml configures the node."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from lfo_primitives_ros.maze.layout import load_layout
from lfo_sim_bridge.camera import CameraModel
from lfo_sim_bridge.maze.play import CameraFrame, play_demonstration
from lfo_vision.config import load_tracker_params
from lfo_vision.tracker import TrackerParams
from support.ros_graph import REPO_ROOT

LAYOUT = load_layout(REPO_ROOT / 'config' / 'maze' / 'layouts' / 'serpentine.yaml')
CAMERA = CameraModel()


def shipped_tracker_params(**changes: object) -> TrackerParams:
    return dataclasses.replace(load_tracker_params(REPO_ROOT / 'config' / 'maze' / 'vision.yaml'), **changes)


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(0)


@pytest.fixture(scope='session')
def game() -> list[CameraFrame]:
    """A demonstrated game's camera frames, with the marble's true state at each."""
    return play_demonstration(LAYOUT, seed=0).frames


def rms(values: list[float]) -> float:
    return math.sqrt(sum(v * v for v in values) / len(values))
