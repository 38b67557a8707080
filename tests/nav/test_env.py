"""The Gymnasium environment dav/Navigate-v0: conformance, rewards, registration."""

import math
import subprocess
import sys

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import dav  # noqa: F401  (registers dav/Navigate-v0)
from dav.world import parse_world

HALL = """\
name: hall
size: [12.0, 5.0]
walls: [[[0, 0], [12, 0], [12, 5], [0, 5], [0, 0]]]
start: [1.5, 2.0, 0.0]
goals: {G1: [10.5, 3.0]}
"""


def test_navigate_env_passes_the_gymnasium_checker_and_renders():
    env = gym.make("dav/Navigate-v0", world=parse_world(HALL), render_mode="rgb_array")
    check_env(env.unwrapped, skip_render_check=False)
    obs, info = env.reset(seed=5)
    assert obs["scan"].shape == (361,)
    assert obs["heading"][0] == pytest.approx(math.atan2(1.0, 9.0))
    frame = env.render()
    assert frame.ndim == 3 and frame.shape[2] == 3 and frame.dtype == np.uint8
    total = 0.0
    for _ in range(200):
        obs, reward, terminated, truncated, info = env.step(
            np.array([1.0, 0.6 * obs["heading"][0]])
        )
        total += reward
        if terminated:
            break
    assert info["arrived"] and total > 10.0


def test_import_dav_alone_registers_the_environment_without_loading_it():
    code = (
        "import sys, gymnasium as gym, dav;"
        "assert 'dav.nav' not in sys.modules;"
        "env = gym.make('dav/Navigate-v0');"
        "print(env.reset(seed=0)[0]['scan'].shape)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "(361,)"
