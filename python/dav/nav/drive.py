"""The on-line loop: drive a simulated robot with a brain, a teacher and a planner.

At a fixed 10 Hz mental cycle in simulated time (thesis 5.4.1): read the scan and the
odometry velocity, take the planned heading (or straight ahead when wandering), build the
context, let the teacher impose an action when the robot's is wrong (training the brain), and
execute the imposed or the retrieved action.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from dav.nav.localize import PoseFilter
from dav.nav.navigator import Brain, relative
from dav.nav.planner import GridPlanner, HeadingSmoother
from dav.teach.oracle import Oracle
from dav.world.beacons import observe_beacons
from dav.world.sim import Simulator


@dataclass
class RunResult:
    success: bool
    collisions: int
    time: float
    path_length: float
    min_clearance: float
    imposed: int  # actions the teacher imposed (samples learned)
    trajectory: np.ndarray = field(repr=False)
    pose_error: float = 0.0  # the localizer's largest position error (m), if there was one

    def summary(self) -> dict:
        return {
            "success": self.success,
            "collisions": self.collisions,
            "time": self.time,
            "path_length": self.path_length,
            "min_clearance": self.min_clearance,
            "imposed": self.imposed,
            "pose_error": self.pose_error,
        }


def drive(
    sim: Simulator,
    brain: Brain | None,
    *,
    controller=None,
    seconds: float,
    goal=None,
    planner: GridPlanner | None = None,
    teacher: Oracle | None = None,
    scope: float = 15.0,
    localizer: PoseFilter | None = None,
    goal_radius: float = 0.5,
    stop_on_collision: bool = True,
    dt: float = 0.1,
    on_cycle: Callable[[dict], None] | None = None,
) -> RunResult:
    """Runs one episode from the simulator's current state.

    With a ``localizer`` the planner works from its pose estimate (odometry fused with the
    beacons the laser sees) instead of the true pose; its largest position error is reported.

    ``controller`` (an object with ``action(ranges, bearings, max_range, heading, velocity)``,
    such as the oracle or the dynamic window baseline) drives instead of a brain.

    With ``goal`` the episode succeeds on reaching it (within ``goal_radius``); without, it
    succeeds by lasting ``seconds`` without a collision (wandering). A ``planner`` gives the
    heading towards the goal (re-planned inside ``scope`` when the path is obstructed);
    without one the heading is the straight bearing to the goal, or 0 when wandering.
    """
    laser = sim.laser
    smoother = HeadingSmoother(10)
    if (brain is None) == (controller is None):
        raise ValueError("drive needs exactly one of a brain and a controller")
    if teacher is not None and brain is None:
        raise ValueError("a teacher needs a brain to teach")
    if planner is not None:
        if goal is None:
            raise ValueError("a planner needs a goal")
        planner.plan(goal)
    result = sim.last
    poses = [sim.pose.copy()]
    collisions, imposed, length, least = 0, 0, 0.0, math.inf
    touching = False
    steps = int(round(seconds / dt))
    success = False
    worst = 0.0
    for _ in range(steps):
        true_pose = result.pose
        if (
            goal is not None
            and math.hypot(goal[0] - true_pose[0], goal[1] - true_pose[1]) <= goal_radius
        ):
            success = True
            break
        pose = true_pose if localizer is None else localizer.x
        heading = 0.0
        if planner is not None:
            if result.new_scan:
                planner.observe(pose, result.scan, laser.bearings, laser.max_range)
                if planner.obstructed(pose, scope):
                    planner.replan(pose, result.scan, laser.bearings, scope)
            planned = planner.heading(pose)
            if planned is not None:
                heading = relative(smoother(planned), pose[2])
        elif goal is not None:
            heading = relative(math.atan2(goal[1] - pose[1], goal[0] - pose[0]), pose[2])
        velocity = (result.velocity[0], result.velocity[2])
        attention = None
        if controller is not None:
            action = controller.action(
                result.scan, laser.bearings, laser.max_range, heading, velocity
            )
        else:
            x, z, attention = brain.features(result.scan, velocity, heading)
            action = brain.act(x)
        if teacher is not None:
            lesson = teacher.intervene(
                action, result.scan, laser.bearings, laser.max_range, heading, velocity
            )
            if lesson is not None:
                brain.learn(z, velocity, heading, lesson)
                imposed += 1
                action = lesson
        if action is None:
            action = np.zeros(2)
        result = sim.step(action, dt)
        if localizer is not None:
            localizer.predict(result.velocity, dt)
            if result.new_scan:
                localizer.update(observe_beacons(sim))
            worst = max(worst, localizer.error(result.pose))
        length += float(np.hypot(*(result.pose[:2] - poses[-1][:2])))
        poses.append(result.pose.copy())
        least = min(least, sim.clearance())
        if on_cycle is not None:
            on_cycle(
                {"result": result, "action": action, "heading": heading, "attention": attention}
            )
        if result.collision:
            collisions += not touching  # a collision is counted once, however long it lasts
            if stop_on_collision:
                break
        touching = result.collision
    if goal is None:
        success = collisions == 0
    return RunResult(success, collisions, sim.time, length, least, imposed, np.array(poses), worst)
