"""The simulator: a kinematic Dav base in a world with walls, obstacles and walking people.

``Simulator.step(command, dt)`` moves the people, then the robot (limited in speed and
acceleration), refuses any move that would make the footprint touch a wall, an obstacle or a
person (the robot stays put and the step is flagged ``collision``), integrates the casters'
steering angles, reads the encoders (q_dot = B(phi) v plus noise, eq. 2.7), updates dead
reckoning (eq. 5.16) and returns a laser scan (the latest one between scans, thesis 2.6.2).
Everything random draws from the simulator's own seeded generator. The people, the base and
the ray casting are stepped in the Rust core (``dav_core::crowd``, ``dav_core::kinematic``,
``dav_core::geometry``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import shapely

from dav import _core
from dav.geometry import wrap
from dav.world.model import Person, World, WorldError
from dav.world.robot import RobotSpec


def index_cell(n_segments: int, size: tuple[float, float]) -> float:
    """The segment index's grid pitch (m): half the side of the square each segment would
    have to itself, within [0.5, 2]. A ray then crosses few empty cells in a sparse world
    and tests few segments a cell in a dense one (BARN's 2,500 segments in 6.5 m x 16 m);
    the ranges do not depend on it."""
    side = math.sqrt(size[0] * size[1] / max(n_segments, 1))
    return min(max(side / 2, 0.5), 2.0)


class Crowd:
    """People walking polylines at constant speeds (a closed tour, or there and back for a
    two-point path, when ``loop``; otherwise to the end and stop), all stepped at once in the
    Rust core (``dav_core::crowd``).

    People keep 5 cm from the robot's footprint. A person whose ``sidestep`` is positive
    steps aside (at 1 m/s, to the right by preference, up to ``sidestep`` either way, never
    into a wall) when the robot is in the way within 2 m ahead, backs off along the path when
    pressed, and drifts back to the path at half that speed once the way is clear; a person
    whose ``sidestep`` is 0 waits."""

    def __init__(self, people: tuple[Person, ...]):
        paths = []
        for p in people:
            path = p.path
            if p.loop and (len(path) == 2 or not np.allclose(path[0], path[-1])):
                path = np.vstack([path, path[:1]])
            paths.append(path)
        n = len(paths)
        m = max([len(p) for p in paths] + [2])
        points = np.zeros((n, m, 2))
        cum = np.full((n, m), np.inf)
        for i, path in enumerate(paths):
            points[i, : len(path)] = path
            points[i, len(path) :] = path[-1]
            cum[i, : len(path)] = np.concatenate(
                [[0.0], np.cumsum(np.hypot(*np.diff(path, axis=0).T))]
            )
        total = np.array([c[np.isfinite(c)][-1] for c in cum]) if n else np.zeros(0)
        self.core = _core.CrowdCore(
            points.reshape(-1, 2),
            cum,
            total,
            [p.loop for p in people],
            np.array([p.speed for p in people], dtype=np.float64),
            np.array([p.radius for p in people], dtype=np.float64),
            np.array([p.sidestep for p in people], dtype=np.float64),
        )
        self._update()

    def _update(self) -> None:
        """``people``: the people as (cx, cy, r) rows, read-only, shared with the core's calls
        (a step replaces it)."""
        self.people = self.core.circles()
        self.people.flags.writeable = False

    def __len__(self) -> int:
        return len(self.people)

    def step(self, dt: float, pose, half, walls: _core.SegmentIndexCore) -> None:
        """Everyone steps on for ``dt`` seconds, the robot's footprint of half sizes ``half``
        (length / 2, width / 2) at ``pose`` (x, y, yaw)."""
        if len(self):
            self.core.step(dt, pose, half, walls)
            self._update()

    def circles(self) -> np.ndarray:
        """The people as (cx, cy, r) rows (a copy)."""
        return self.people.copy()


@dataclass
class StepResult:
    scan: np.ndarray  # ranges (n_beams,)
    q_dot: np.ndarray  # encoder joint rates (8,): phi_dot_1, rho_dot_1, ...
    phi: np.ndarray  # steering angles (4,)
    velocity: np.ndarray  # body velocity estimated from the encoders (eq. 5.16)
    pose: np.ndarray  # true pose (x, y, yaw): for evaluation only
    odometry: np.ndarray  # dead-reckoned pose
    collision: bool
    time: float
    new_scan: bool = True
    info: dict = field(default_factory=dict)


class Simulator:
    """See the module docstring. ``robot`` is the body simulated (default Dav's); ``seed``
    makes every run reproducible; ``start`` is the first pose (default: the world's start)."""

    def __init__(
        self,
        world: World,
        *,
        robot: RobotSpec | None = None,
        encoder_noise: float = 0.01,
        seed: int | None = None,
        dynamics: bool = False,
        start=None,
    ):
        self.world = world
        self.robot = robot or RobotSpec.dav()
        if dynamics and self.robot.inertia is None:
            raise ValueError(f"robot {self.robot.name!r} has no base inertias to simulate")
        self.dynamics = dynamics
        self.laser, self.base = self.robot.laser, self.robot.base
        self.footprint, self.limits = self.robot.footprint, self.robot.limits
        if not encoder_noise >= 0:
            raise ValueError(f"encoder_noise must be >= 0 (rad/s), got {encoder_noise}")
        self.encoder_noise = encoder_noise
        segs = np.ascontiguousarray(world.segments(unknown=True))
        self.index = _core.SegmentIndexCore(segs, index_cell(len(segs), world.size))
        foot, lim = self.footprint, self.limits
        self._half = (foot.half_length, foot.half_width)
        self._body = _core.KinematicBaseCore(
            self._half, (lim.accel, lim.accel, lim.alpha), self.base.dims
        )
        self.solid = shapely.union_all([shapely.Polygon(o.polygon) for o in world.obstacles])
        self.reset(start, seed=seed)

    # -- state --------------------------------------------------------------------------------

    def reset(self, pose=None, *, seed: int | None = None) -> StepResult:
        """Puts the robot at ``pose`` (default: the world's start) and the people at the
        starts of their paths."""
        if seed is not None or not hasattr(self, "rng"):
            self.rng = np.random.default_rng(seed)
        if pose is None:
            if self.world.start is None:
                raise WorldError(f"{self.world.source}: start: the world has no start pose")
            pose = self.world.start
        pose = np.array(pose, dtype=np.float64)
        if pose.shape != (3,) or not np.isfinite(pose).all():
            raise ValueError(f"pose must be finite (x, y, yaw), got {pose}")
        self.crowd = Crowd(self.world.people)
        inside = not self.solid.is_empty and shapely.contains_xy(self.solid, *pose[:2])
        if inside or self.blocked(pose):
            where = tuple(round(float(v), 3) for v in pose)
            raise WorldError(
                f"{self.world.source}: start: the footprint at {where} "
                "touches a wall, an obstacle or a person"
            )
        self.pose = pose
        self.odometry = pose.copy()
        self.velocity = np.zeros(3)
        self.phi = np.zeros(4)
        self.joint_rates = np.zeros(8)
        self.time = 0.0
        self._next_scan = 0.0
        self.scan = self.laser.measure(self.index, self.pose, self.circles(), self.rng)
        self._next_scan = 1.0 / self.laser.rate_hz
        return self._result(np.zeros(8), np.zeros(3), False, True)

    def circles(self) -> np.ndarray:
        """The people as (cx, cy, r) rows."""
        return self.crowd.circles()

    def blocked(self, pose, circles: np.ndarray | None = None) -> bool:
        """Would the footprint at ``pose`` touch a wall, an obstacle or a person?"""
        circles = self.circles() if circles is None else circles
        x, y, yaw = (float(v) for v in pose)
        return self._body.blocked(self.index, circles, (x, y, yaw))

    # -- stepping -----------------------------------------------------------------------------

    def _target(self, command) -> tuple[float, float, float]:
        """The command as (v_x, v_y, omega) within the speed limits."""
        c = np.asarray(command, dtype=np.float64).ravel().tolist()
        if len(c) == 2:
            c = [c[0], 0.0, c[1]]
        if len(c) != 3 or not all(map(math.isfinite, c)):
            raise ValueError(
                f"command must be finite (v, omega) or (v_x, v_y, omega), got {command}"
            )
        lim = self.limits
        vx, vy, w = c
        return (
            min(max(vx, lim.v_min), lim.v_max),
            min(max(vy, -lim.v_lateral), lim.v_lateral),
            min(max(w, -lim.omega_max), lim.omega_max),
        )

    PERIOD = 0.01  # s: the base controller's sampling in the dynamic model (thesis 2.5.4)
    GAIN = 5.0  # 1/s: its velocity servo

    def _drive_dynamics(self, target, dt: float) -> tuple[np.ndarray, bool]:
        """The dynamic model (``dynamics=True``): the base's Lagrangian dynamics on viscous
        tyres under the feedback-linearising controller of Fig. 2.15, servoing the body
        velocity toward ``target`` (``dav_core::body::base``; the servo and its acceleration
        limits set the ramp), one 10 ms period at a time; a period whose end pose touches
        anything is undone and the base stopped. The joint rates returned are the encoders'
        increments over the step by its length."""
        lim, robot = self.limits, self.robot
        max_accel = (lim.accel, lim.accel, lim.alpha)
        collision = False
        state = (tuple(self.pose), tuple(self.velocity), tuple(self.phi), tuple(self.joint_rates))
        circles = self.circles()
        # the steering joints settle on their tyres with I_s / (b^2 c): take substeps of
        # half of it at most (explicit integration), and at least 20 a period
        settle = robot.inertia.i_s / (self.base.b**2 * robot.tyre)
        substeps = max(20, math.ceil(self.PERIOD / (0.5 * settle)))
        periods = max(1, round(dt / self.PERIOD))
        turned = np.zeros(8)  # the encoders' increments over the step
        for _ in range(periods):
            after = _core.base_track(
                self.base.dims,
                robot.inertia.values,
                robot.tyre,
                0.0,
                state,
                tuple(target),
                self.GAIN,
                max_accel,
                1,
                self.PERIOD,
                substeps,
            )
            if self.blocked(np.array(after[0]), circles):
                collision = True
                state = (state[0], (0.0, 0.0, 0.0), state[2], (0.0,) * 8)
                break
            turned += 0.5 * self.PERIOD * (np.array(state[3]) + after[3])
            state = after
        self.pose, self.velocity = np.array(state[0]), np.array(state[1])
        self.phi, self.joint_rates = np.array(state[2]), np.array(state[3])
        return turned / (periods * self.PERIOD), collision

    def step(self, command, dt: float = 0.1) -> StepResult:
        """Advances the world by dt seconds under the commanded body velocity."""
        if not (math.isfinite(dt) and dt > 0):
            raise ValueError(f"dt must be a positive number of seconds, got {dt}")
        target = self._target(command)
        self.crowd.step(dt, self.pose.tolist(), self._half, self.index)
        noise = (
            self.rng.normal(0.0, self.encoder_noise, size=8)
            if self.encoder_noise > 0
            else np.zeros(8)
        )
        odometry = self.odometry.tolist()
        if self.dynamics:
            q_dot, collision = self._drive_dynamics(target, dt)
            q_dot = q_dot + noise
            estimate, odometry = self._body.dead_reckon(
                tuple(self.phi.tolist()), tuple(q_dot.tolist()), odometry, dt
            )
        else:
            pose, velocity, phi, q_dot, estimate, odometry, collision = self._body.step(
                self.index,
                self.crowd.people,
                self.pose.tolist(),
                self.velocity.tolist(),
                self.phi.tolist(),
                odometry,
                target,
                dt,
                noise.tolist(),
            )
            self.pose, self.velocity, self.phi = np.array(pose), np.array(velocity), np.array(phi)
        self.pose[2] = wrap(self.pose[2])
        self.odometry = np.array(odometry)
        self.time += dt
        new_scan = self.time + 1e-9 >= self._next_scan
        if new_scan:
            self.scan = self.laser.measure(self.index, self.pose, self.crowd.people, self.rng)
            self._next_scan += 1.0 / self.laser.rate_hz
        return self._result(np.array(q_dot), np.array(estimate), collision, new_scan)

    def _result(self, q_dot, estimate, collision: bool, new_scan: bool) -> StepResult:
        """The step's result, also kept as ``self.last`` for whoever drives next."""
        self.last = StepResult(
            self.scan.copy(),
            q_dot,
            self.phi.copy(),
            estimate,
            self.pose.copy(),
            self.odometry.copy(),
            collision,
            self.time,
            new_scan,
        )
        return self.last

    def clearance(self, radius: float = 5.0) -> float:
        """Distance from the footprint to the nearest wall, obstacle or person (approximate:
        from the footprint's corners and centre to the segments, exact for the people)."""
        pts = np.vstack([self.footprint.corners(self.pose), self.pose[:2]])
        walls = min(self.index.clearance(float(px), float(py), radius) for px, py in pts)
        c = self.circles()
        people = self.footprint.distance_to(self.pose, c[:, 0], c[:, 1]) - c[:, 2]
        return float(min(walls, people.min())) if len(c) else walls
