"""The Gymnasium environment ``dav/Navigate-v0``: drive the simulated Dav base to a goal.

Observation (a dict): ``scan`` (the 361 laser ranges), ``velocity`` (the body velocity
(v_x, v_y, omega) estimated from the encoders, eq. 5.16) and ``heading`` (the direction to
follow, in the robot frame: the straight bearing to the goal until a planner supplies one).
Action: (v, omega). Reward: progress towards the goal in metres, -10 for a collision (which
ends the episode), +10 on arrival within ``goal_radius``. Each step is one cycle of the
sensorimotor loop every experiment runs (:class:`~dav.nav.drive.Episode`), with the agent's
action in it.

>>> import gymnasium as gym, dav
>>> env = gym.make("dav/Navigate-v0")
>>> obs, info = env.reset(seed=0)
>>> obs["scan"].shape
(361,)
"""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from dav.geometry import bearing_from
from dav.nav.drive import Episode
from dav.world import World, load_world
from dav.world.robot import RobotSpec
from dav.world.sim import Simulator


class NavigateEnv(gym.Env):
    metadata = {"render_modes": ["rgb_array"], "render_fps": 10}

    def __init__(
        self,
        world: World | str = "unknown-obstacles",
        goal: str | None = None,
        *,
        dt: float = 0.1,
        max_steps: int = 3000,
        goal_radius: float = 0.5,
        robot: RobotSpec | None = None,
        render_mode: str | None = None,
        sim_options: dict | None = None,
    ):
        self.world = load_world(world) if isinstance(world, str) else world
        if not self.world.goals:
            raise ValueError(f"{self.world.source}: goals: the world has no goal to navigate to")
        name = goal if goal is not None else next(iter(self.world.goals))
        if name not in self.world.goals:
            raise ValueError(f"unknown goal {name!r}; the world has {sorted(self.world.goals)}")
        self.goal = np.array(self.world.goals[name])
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        self.render_mode = render_mode
        self.dt, self.max_steps, self.goal_radius = dt, max_steps, goal_radius
        self.sim = Simulator(self.world, robot=robot, **(sim_options or {}))
        lim = self.sim.limits
        n = self.sim.laser.n_beams
        self.observation_space = spaces.Dict(
            {
                "scan": spaces.Box(0.0, self.sim.laser.max_range, shape=(n,), dtype=np.float64),
                "velocity": spaces.Box(-10.0, 10.0, shape=(3,), dtype=np.float64),
                "heading": spaces.Box(-math.pi, math.pi, shape=(1,), dtype=np.float64),
            }
        )
        self.action_space = spaces.Box(
            np.array([lim.v_min, -lim.omega_max]),
            np.array([lim.v_max, lim.omega_max]),
            dtype=np.float64,
        )
        self.episode: Episode | None = None

    def _obs(self, result) -> dict:
        return {
            "scan": result.scan,
            "velocity": result.velocity,
            "heading": np.array([bearing_from(result.pose, self.goal)]),
        }

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        sim_seed = int(self.np_random.integers(2**63)) if seed is not None else None
        result = self.sim.reset((options or {}).get("pose"), seed=sim_seed)
        self.episode = Episode(
            self.sim, None, goal=self.goal, goal_radius=self.goal_radius, dt=self.dt
        )
        self.steps = 0
        self._distance = float(np.hypot(*(self.goal - result.pose[:2])))
        return self._obs(result), {"pose": result.pose}

    def step(self, action):
        if self.episode is None:
            raise RuntimeError("call reset() before step()")
        action = np.asarray(action, dtype=np.float64)
        if action.shape != (2,) or not np.isfinite(action).all():
            raise ValueError(f"action must be finite (v, omega), got {action}")
        clipped = np.clip(action, self.action_space.low, self.action_space.high)
        result = self.episode.cycle(clipped).result
        self.steps += 1
        distance = float(np.hypot(*(self.goal - result.pose[:2])))
        reward = self._distance - distance
        self._distance = distance
        arrived = self.episode.at_goal
        reward += 10.0 if arrived else 0.0
        reward -= 10.0 if result.collision else 0.0
        terminated = bool(arrived or result.collision)
        truncated = self.steps >= self.max_steps and not terminated
        info = {"pose": result.pose, "collision": result.collision, "arrived": arrived}
        return self._obs(result), float(reward), terminated, truncated, info

    def render(self):
        if self.render_mode != "rgb_array":
            return None
        from dav.plotting import figure
        from dav.world.draw import draw_robot, draw_scan, draw_trajectory, draw_world

        fig, (ax,) = figure(width=6.0, height=5.0)
        draw_world(ax, self.world, people_at=self.sim.circles())
        draw_trajectory(ax, np.array(self.episode.poses))
        draw_scan(
            ax, self.sim.pose, self.sim.scan, self.sim.laser.bearings, self.sim.laser.max_range
        )
        draw_robot(ax, self.sim.footprint.corners(self.sim.pose), self.sim.pose)
        fig.canvas.draw()
        image = np.asarray(fig.canvas.buffer_rgba())[..., :3].copy()
        import matplotlib.pyplot as plt

        plt.close(fig)
        return image
