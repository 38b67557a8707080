"""Teaching on the 16 scenes of ``scenarios-16`` (thesis 5.5), as the navigation experiments
share it, and the drivers they compare.

The first brain drives (it performs while it learns) from each scene's start towards its goal;
the teacher, steering along the planner's heading, imposes an action whenever the brain's is
unsafe or off the mark, and every brain learns each imposed action, so several trees see the
same labelled samples, gathered where the driving brain's own mistakes lead (as the thesis's
trainers corrected the robot). The loop is :class:`~dav.nav.drive.Episode`'s.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from dav.experiments.runner import Context
from dav.nav import presets
from dav.nav.drive import Episode
from dav.nav.dwa import DynamicWindow
from dav.nav.navigator import Brain
from dav.nav.oracle import Oracle
from dav.world import load_world
from dav.world.robot import RobotSpec
from dav.world.sim import Simulator

VISIT = 300  # cycles at most per visit of a scene (30 s)


def teach(
    brains: list[Brain],
    ctx: Context,
    samples: int,
    *,
    give_heading: bool = False,
    teacher: Oracle | None = None,
) -> dict[str, np.ndarray]:
    """Teaches on every scene in turn until ``samples`` actions have been imposed.

    The brains are told the planner's heading only with ``give_heading`` (Example 1 learns
    obstacle avoidance alone: Example 3 adds headings); ``teacher`` defaults to the avoidance
    teacher. Returns the labelled samples (raw
    scans, velocities, headings as the brains saw them, actions), for cross-validation.
    """
    world = load_world("scenarios-16")
    planner = presets.planner(world)
    teacher = teacher if teacher is not None else presets.avoidance_teacher()
    log: dict[str, list] = {"scan": [], "velocity": [], "heading": [], "action": []}

    def lesson(scan, velocity, heading, action) -> None:
        for brain in brains[1:]:
            brain.learn_one(scan, velocity, heading, action)
        for key, value in zip(log, (scan, velocity, heading, action), strict=True):
            log[key].append(np.asarray(value, dtype=np.float64))

    scenes = world.meta["scenarios"]
    visit = 0
    while len(log["action"]) < samples:
        scene = scenes[visit % len(scenes)]
        sim = Simulator(world, seed=ctx.seed * 1000 + visit)
        sim.reset(scene["start"])
        run = Episode(
            sim,
            brains[0],
            goal=world.goals[scene["goal"]],
            planner=planner,
            sense=False,  # the scenes are known whole
            heading_in_context=give_heading,
            teacher=teacher,
            on_lesson=lesson,
        )
        visit_scene(run, VISIT, enough=lambda: len(log["action"]) >= samples)
        visit += 1
    return {k: np.array(v) for k, v in log.items()}


def visit_scene(run: Episode, cycles: int, enough: Callable[[], bool] = lambda: False) -> None:
    """Drives a teaching episode for at most ``cycles`` cycles: until its goal, a collision (the
    lesson of a scene ends where the robot touched something) or ``enough()``."""
    for _ in range(cycles):
        if enough() or run.at_goal:
            break
        if run.cycle().result.collision:
            break


def brain_with_headings(ctx: Context, bar) -> Brain:
    """:func:`~dav.nav.presets.goal_brain` taught with goal headings (thesis Example 3), as the
    goal-directed experiments use it: 2,000 samples, 600 with ``--quick``."""
    task = bar.add_task("teaching a brain on scenarios-16 with goal headings", total=1)
    brain = presets.goal_brain()
    samples = 600 if ctx.quick else 2000
    teach([brain], ctx, samples, give_heading=True, teacher=presets.goal_teacher())
    bar.advance(task)
    return brain


DRIVER_NAMES = {
    "learned": "learned navigator (IHDR)",
    "dwa": "dynamic window approach",
    "oracle": "scripted teacher",
}


def drivers(brain: Brain, robot: RobotSpec | None = None) -> dict[str, dict]:
    """The drivers the navigation experiments compare (keys of :data:`DRIVER_NAMES`), as the
    keyword arguments that make :func:`~dav.nav.drive.drive` use each."""
    robot = robot or RobotSpec.dav()
    return {
        "learned": {"brain": brain},
        "dwa": {"brain": None, "controller": DynamicWindow(robot)},
        "oracle": {"brain": None, "controller": Oracle(robot)},
    }
