"""The on-line loop: drive a simulated robot with a brain, a teacher and a planner.

At a fixed 10 Hz mental cycle in simulated time (thesis 5.4.1): read the scan and the
odometry velocity, take the planned heading (or a route's, or straight ahead when wandering),
build the context, let the teacher impose an action when the robot's is wrong (training the
brain), and execute the imposed or the retrieved action. :class:`Episode` is the one such
loop, advanced a cycle at a time: the teaching UI, every experiment and the Gymnasium
environment drive it; :func:`drive` runs one to the end.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from dav.geometry import bearing_from, relative
from dav.nav.caution import Caution
from dav.nav.controller import Controller, Teacher
from dav.nav.guard import Guard
from dav.nav.localize import PoseFilter
from dav.nav.navigator import Brain
from dav.nav.planner import GridPlanner, HeadingSmoother
from dav.nav.route import Route
from dav.world.beacons import observe_beacons
from dav.world.sim import Simulator

GUARDED = 5  # the primed contexts whose actions the guard may release instead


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


@dataclass
class Cycle:
    """What one mental cycle saw and did."""

    result: object  # the simulator's StepResult after the action
    action: np.ndarray  # the executed (v, omega)
    heading: float  # the heading in the robot frame the context carried
    attention: np.ndarray | None  # the attention vector (brains only)
    z: np.ndarray | None  # the post-attentional scan of the context
    scan: np.ndarray  # the raw scan the context was built from
    velocity: tuple[float, float]  # the context's (v, omega) before the action
    source: str  # who chose it: "person", "teacher", "brain", "guard", "controller" or "agent"
    primed: list = field(default_factory=list, repr=False)  # primed contexts (with values)
    veto: str | None = None  # what the guard released instead of the brain's (Guard.release)


class Episode:
    """One run from the simulator's current state, advanced by :meth:`cycle`.

    With a ``localizer`` the planner works from its pose estimate (odometry fused with the
    beacons the laser sees) instead of the true pose; its largest position error is reported.

    ``controller`` (a :class:`~dav.nav.controller.Controller`, such as the oracle or the
    dynamic window baseline) drives instead of a brain. With neither, every cycle must be
    given its action (an agent's, as in the Gymnasium environment).

    With ``goal`` the episode succeeds on reaching it (within ``goal_radius``); without, it
    succeeds by lasting without a collision (wandering). A ``planner`` gives the heading
    towards the goal; with ``sense`` it marks what the laser sees and re-plans inside ``scope``
    when the path is obstructed (off where the map is known whole). A ``route`` gives the
    heading along a loop; without either the heading is the straight bearing to the goal, or 0
    when wandering. With ``heading_in_context`` false only the teacher is told the heading
    (wall following and obstacle avoidance: the brain sees the scan and its velocity, thesis
    4.3.1, Example 1).

    ``on_lesson(scan, velocity, heading, action)`` is called with every lesson (an imposed, a
    taught or a rehearsed action) after the brain has learned it, so that other brains learn
    the same.
    With ``learns_stands`` false a teacher's stand is executed but not learned (``held``
    counts them): boxed in, the teacher holds the robot, which is no way of driving, and a
    nearest-prototype brain that learned it retrieves it again wherever it comes to rest.

    ``values=True`` lets the brain's value system choose among its primed contexts (and queue
    them for rewards), at the cost of a retrieval per cycle. A ``guard`` (the motor gate's
    innate veto, :class:`~dav.nav.guard.Guard`) replaces a brain's action whose arc would not
    stay clear by another primed context's, or stops; ``vetoed`` counts its vetoes. A
    ``caution`` (:class:`~dav.nav.caution.Caution`) slows a brain's action by how far its
    context lies from the nearest taught one, and where its nearest disagree on the turn,
    before the guard or a teacher sees it (the experiments give it only to drives without a
    teacher). With ``learns_vetoes`` the brain learns each action the guard released instead of
    its own (a rehearsal: the innate gate's choices become lessons, thesis 3.5.4's learned
    behaviour overriding the innate one as it matures; its stops held unless
    ``learns_stands``); ``rehearsed`` counts them.
    """

    def __init__(
        self,
        sim: Simulator,
        brain: Brain | None,
        *,
        controller: Controller | None = None,
        goal=None,
        planner: GridPlanner | None = None,
        sense: bool = True,
        route: Route | None = None,
        heading_in_context: bool = True,
        teacher: Teacher | None = None,
        scope: float = 15.0,
        localizer: PoseFilter | None = None,
        goal_radius: float = 0.5,
        values: bool = False,
        guard: Guard | None = None,
        caution: Caution | None = None,
        on_lesson: Callable[..., None] | None = None,
        learns_stands: bool = True,
        learns_vetoes: bool = False,
        dt: float = 0.1,
    ):
        if brain is not None and controller is not None:
            raise ValueError("an episode is driven by a brain or a controller, not both")
        if teacher is not None and brain is None:
            raise ValueError("a teacher needs a brain to teach")
        if learns_vetoes and (guard is None or teacher is not None):
            raise ValueError("an episode that learns the guard's vetoes needs a guard, no teacher")
        if planner is not None:
            if goal is None:
                raise ValueError("a planner needs a goal")
            planner.plan(goal)
        if planner is not None and route is not None:
            raise ValueError("give a planner or a route, not both")
        self.sim, self.brain, self.controller, self.teacher = sim, brain, controller, teacher
        self.goal, self.planner, self.route, self.scope = goal, planner, route, scope
        self.sense, self.heading_in_context, self.on_lesson = sense, heading_in_context, on_lesson
        self.learns_stands, self.held = learns_stands, 0
        self.learns_vetoes, self.rehearsed = learns_vetoes, 0
        self.localizer, self.goal_radius, self.values, self.dt = localizer, goal_radius, values, dt
        self.guard, self.vetoed, self.caution = guard, 0, caution
        self.smoother = HeadingSmoother(10)
        self.result = sim.last
        self.poses = [sim.pose.copy()]
        self.collisions, self.imposed, self.length, self.least = 0, 0, 0.0, math.inf
        self.worst = 0.0
        self.reached = False
        self._touching = False

    def _heading(self, pose) -> tuple[float, float]:
        """(heading for the teacher, heading for the brain's context), robot frame."""
        laser, result = self.sim.laser, self.result
        h = 0.0
        if self.planner is not None:
            if result.new_scan and self.sense:
                self.planner.observe(pose, result.scan, laser.bearings, laser.max_range)
                if self.planner.obstructed(pose, self.scope):
                    self.planner.replan(pose, result.scan, laser.bearings, self.scope)
            planned = self.planner.heading(pose)
            h = 0.0 if planned is None else relative(self.smoother(planned), pose[2])
        elif self.route is not None:
            h = relative(self.route.heading(pose), pose[2])
        elif self.goal is not None:
            h = bearing_from(pose, self.goal)
        return h, (h if self.heading_in_context else 0.0)

    @property
    def at_goal(self) -> bool:
        if self.goal is None:
            return False
        p = self.result.pose
        return math.hypot(self.goal[0] - p[0], self.goal[1] - p[1]) <= self.goal_radius

    def cycle(self, imposed=None) -> Cycle:
        """One mental cycle; ``imposed`` (v, omega) is a person's action, which overrides the
        teacher, trains the brain (if there is one) and is executed."""
        sim, laser, result, brain = self.sim, self.sim.laser, self.result, self.brain
        pose = result.pose if self.localizer is None else self.localizer.x
        if self.route is not None:
            self.route.advance(result.pose)
        teach_heading, heading = self._heading(pose)
        velocity = (float(result.velocity[0]), float(result.velocity[2]))
        scan = result.scan
        attention = z = None
        primed: list = []
        source, veto = "brain", None
        if self.controller is not None:
            source = "controller"
            action = self.controller.action(
                result.scan, laser.bearings, laser.max_range, teach_heading, velocity
            )
        elif brain is None:
            if imposed is None:
                raise ValueError("an episode without a brain or a controller needs an action")
            action = None
        else:
            x, z, attention = brain.features(result.scan, velocity, heading)
            action, primed = brain.decide(x) if self.values else (brain.act(x), [])
            cautious = self.caution is not None and action is not None
            guarded = self.guard is not None and action is not None and imposed is None
            # the primed contexts the caution and the guard look at, retrieved once for both
            wanted = max(self.caution.neighbours if cautious else 0, GUARDED if guarded else 0)
            nearby = primed if len(primed) >= wanted else brain.primed(x, wanted)
            if cautious:
                action = self.caution(action, nearby)
            if guarded:
                others = [p.y for p in nearby[:GUARDED]]
                action, veto = self.guard.release(
                    [action, *others], scan, laser.bearings, laser.max_range, velocity
                )
                self.vetoed += veto is not None
                source = "guard" if veto is not None else source
        lesson = None
        if self.learns_vetoes and veto is not None and (self.learns_stands or action.any()):
            self._learn(scan, velocity, heading, action)  # a rehearsal: the veto's release
            self.rehearsed += 1
        if imposed is not None and brain is None:
            action, source = np.asarray(imposed, dtype=np.float64), "agent"
        elif imposed is not None:
            lesson, source = np.asarray(imposed, dtype=np.float64), "person"
        elif self.teacher is not None:
            lesson = self.teacher.intervene(
                action, result.scan, laser.bearings, laser.max_range, teach_heading, velocity
            )
            source = "teacher" if lesson is not None else source
            if lesson is not None and not (self.learns_stands or lesson.any()):
                action, lesson = lesson, None  # held, not taught
                self.held += 1
        if lesson is not None:
            self._learn(scan, velocity, heading, lesson)
            self.imposed += 1
            action = lesson
        if action is None:
            action = np.zeros(2)
        self.result = result = sim.step(action, self.dt)
        if self.localizer is not None:
            self.localizer.predict(result.velocity, self.dt)
            if result.new_scan:
                self.localizer.update(observe_beacons(sim))
            self.worst = max(self.worst, self.localizer.error(result.pose))
        self.length += float(np.hypot(*(result.pose[:2] - self.poses[-1][:2])))
        self.poses.append(result.pose.copy())
        self.least = min(self.least, sim.clearance())
        if result.collision and not self._touching:
            self.collisions += 1  # a collision is counted once, however long it lasts
        self._touching = result.collision
        self.reached = self.reached or self.at_goal
        return Cycle(result, action, heading, attention, z, scan, velocity, source, primed, veto)

    def _learn(self, scan, velocity, heading, lesson) -> None:
        """The brain learns ``lesson`` in this cycle's context, and so does ``on_lesson``."""
        self.brain.learn_one(scan, velocity, heading, lesson)
        if self.on_lesson is not None:
            self.on_lesson(scan, velocity, heading, lesson)

    def summary(self) -> RunResult:
        success = (self.reached or self.at_goal) if self.goal is not None else self.collisions == 0
        return RunResult(
            success,
            self.collisions,
            self.sim.time,
            self.length,
            self.least,
            self.imposed,
            np.array(self.poses),
            self.worst,
        )


def drive(
    sim: Simulator,
    brain: Brain | None,
    *,
    seconds: float,
    stop_on_collision: bool = True,
    on_cycle: Callable[[Cycle], None] | None = None,
    **episode,
) -> RunResult:
    """Runs an :class:`Episode` (``episode`` are its keyword arguments) for ``seconds`` of
    simulated time, until the goal is reached, or until a collision."""
    run = Episode(sim, brain, **episode)
    for _ in range(int(round(seconds / run.dt))):
        if run.at_goal:
            break
        cycle = run.cycle()
        if on_cycle is not None:
            on_cycle(cycle)
        if cycle.result.collision and stop_on_collision:
            break
    return run.summary()
