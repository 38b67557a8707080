"""Experiment ``crowd``: moving among walking people (thesis Example 2, Fig. 5.10).

Example 2's robot moves safely where "a human guides global motion but local motion is
autonomous" (5.5.2). The global guidance here is the corridor's direction of travel: a
heading along its centreline that turns back at each end (:func:`corridor_route`), told to the
teacher and, in its context, to the brain. The brain (attention at T, nearest-prototype leaves,
:func:`~dav.nav.presets.new_brain`) is taught by the teacher of walking people
(:func:`~dav.nav.presets.crowd_teacher`, which leaves a person who stopped beside it and,
boxed in among people who wait for it, turns its way out after a second; its tracking of
walkers, to yield to them, is off for teaching, as the tuning split chose) in the
crowd's own teaching and tuning corridor, ``tuning-crowd`` (24 m, six other walkers), until it
has 9,310 corrections, twice the thesis's Dav's 4,655, as the tuning split chose (2,000 with
``--quick``); the teacher's stands are executed and not learned (as BARN's: a
nearest-prototype brain that learned them stands wherever it comes to rest among people, and a
person who waits for it waits for ever). "The testing
scenarios were not the same as the training scenarios": it then wanders ``crowd`` (30 m, eight
walkers both ways in two lanes, who wait when the robot is in their way) for 30 simulated
minutes (3 with ``--quick``),
as do the same brain slowing down where its context lies far from anything taught
(``cautious``, :class:`~dav.nav.caution.Caution` at BARN's distance), the same brain behind the
motor gate's innate veto (``guarded``, :class:`~dav.nav.guard.Guard`: an action whose arc
would not stay clear for a second gives way to another primed context's, or a stop), the
teacher itself, the teacher with its tracking on
(``tracking``) and the dynamic window baseline, on the same heading.

Counted for each: collisions (those with a person behind the laser's scan line, whom no
180-degree scan shows, also apart as ``blind``), passes from one end of the corridor to the
other, path length, least clearance, and the longest stop (a person and the robot that wait
for each other show as a long one), and the cycles the veto replaced the brain's action.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from dav.experiments.lessons import DRIVER_NAMES, visit_scene
from dav.experiments.runner import Context, Report
from dav.nav import presets
from dav.nav.caution import Caution
from dav.nav.controller import Teacher
from dav.nav.drive import Episode, drive
from dav.nav.dwa import DynamicWindow
from dav.nav.guard import Guard
from dav.nav.route import Route
from dav.plotting import figure, save
from dav.world import load_world
from dav.world.draw import draw_trajectory, draw_world
from dav.world.sim import Simulator

END = 2.0  # m: a pass ends within this distance of the corridor's far end
THESIS_SAMPLES = 4655  # corrections the thesis's Dav was taught for Example 2 (5.5.2)
SAMPLES = 2 * THESIS_SAMPLES  # corrections taught here: the tuning split's choice
VISIT = 3000  # cycles of a teaching visit (5 minutes)
TEACHING_WORLD = "tuning-crowd"
# Where the tuning split drives its brains: a third corridor, neither taught in nor reported.
TUNING_WORLD = "tuning-crowd-drive"
# The teacher's stands are held, not taught (bench/crowd_settings.py): boxed in by people, it
# stands, and a brain that learned it stands wherever it comes to rest among them.
LEARNS_STANDS = False
TRACKING = 1.0  # s a walker's way is kept clear by the tracking teacher, driving alone
CAUTION = Caution(distance=0.6)  # by the distance alone: its tuning row (BARN's until stop 35)
NAMES = DRIVER_NAMES | {
    "cautious": "learned navigator, cautious where unfamiliar",
    "guarded": "learned navigator behind the innate veto",
    "tracking": "teacher yielding to tracked walkers",
}


def passes(x: np.ndarray, length: float) -> int:
    """How many times the trajectory's x runs from one end of the corridor to the other (from
    within ``END`` of one end wall to within ``END`` of the other)."""
    ends = np.where(x < END, 0, np.where(x > length - END, 1, -1))
    visits = ends[ends >= 0]
    return int(np.count_nonzero(np.diff(visits))) if len(visits) else 0


def corridor_route(world) -> Route:
    """There and back along the corridor's centreline, turning 0.6 m from each end wall (Dav's
    turn on the spot sweeps 0.5 m): a thin loop, its two sides 0.1 m apart. Its progress is
    looked for within 1 m: the other side, 2 d + 0.1 m of arc away at d from a turn, then
    takes it only within 0.45 m of the turn (within the default 3 m, from 1.45 m: the robot
    turned back there, among the people who wait at their path's end, and stood with them)."""
    length, middle = world.size[0], world.size[1] / 2
    ends = (0.6, length - 0.6)
    points = [(ends[0], middle - 0.05), (ends[1], middle - 0.05)]
    points += [(ends[1], middle + 0.05), (ends[0], middle + 0.05)]
    return Route(points, lookahead=1.0, window=1.0)


def teach_in_crowd(
    brain,
    samples: int,
    seed: int,
    *,
    teacher: Callable[[], Teacher] = presets.crowd_teacher,
    give_heading: bool = True,
    learns_stands: bool = LEARNS_STANDS,
):
    """Teaches ``brain`` in :data:`TEACHING_WORLD` until it has ``samples`` corrections: the
    brain drives along the corridor's route, a fresh ``teacher()`` corrects it, each visit
    starting in turn at one end, at the other, or halfway, for at most :data:`VISIT` cycles or
    until a collision. The brain is told the route's heading with ``give_heading``; the
    teacher's stands are learned only with ``learns_stands``."""
    world = load_world(TEACHING_WORLD)
    length, middle = world.size[0], world.size[1] / 2
    starts = [(1.0, middle, 0.0), (length - 1.0, middle, math.pi), (length / 2, middle, 0.0)]
    visit = 0
    while brain.samples < samples:
        sim = Simulator(world, seed=seed * 1000 + 500 + visit, start=starts[visit % len(starts)])
        run = Episode(
            sim,
            brain,
            route=corridor_route(world),
            heading_in_context=give_heading,
            teacher=teacher(),
            learns_stands=learns_stands,
        )
        visit_scene(run, VISIT, enough=lambda: brain.samples >= samples)
        visit += 1
    return brain


class Watch:
    """Per-cycle bookkeeping of a run in the crowd: collisions with a person behind the scan
    line, the longest time the robot stood still, and the cycles the veto acted in."""

    def __init__(self, sim: Simulator, dt: float = 0.1):
        self.sim, self.dt = sim, dt
        self.blind, self.longest, self._still, self.vetoed = 0, 0.0, 0.0, 0
        self._pose = sim.pose.copy()
        self._touching = False

    def __call__(self, cycle) -> None:
        pose = cycle.result.pose
        moved = np.abs(pose - self._pose)
        self._pose = pose.copy()
        self._still = self._still + self.dt if moved.max() < 1e-3 else 0.0
        self.longest = max(self.longest, self._still)
        self.vetoed += cycle.source == "guard"
        touching = cycle.result.collision
        if touching and not self._touching and self._behind(pose):
            self.blind += 1
        self._touching = touching

    def _behind(self, pose) -> bool:
        """Is the person nearest the footprint behind the laser (robot frame x < 0)?"""
        c = self.sim.circles()
        if not len(c):
            return False
        gaps = self.sim.footprint.distance_to(pose, c[:, 0], c[:, 1]) - c[:, 2]
        i = int(np.argmin(gaps))
        if gaps[i] > 0.1:
            return False  # a wall was touched, not a person
        dx, dy = c[i, 0] - pose[0], c[i, 1] - pose[1]
        return math.cos(pose[2]) * dx + math.sin(pose[2]) * dy < 0


def run(ctx: Context) -> Report:
    world = load_world("crowd")
    seconds = 180.0 if ctx.quick else 1800.0
    samples = 2000 if ctx.quick else SAMPLES
    with ctx.progress() as bar:
        task = bar.add_task(f"teaching among walkers in {TEACHING_WORLD}", total=1)
        brain = teach_in_crowd(presets.new_brain(presets.THRESHOLD), samples, ctx.seed)
        bar.advance(task)
        brain.save(ctx.out / "brain-crowd.dav")
        controllers = {
            "learned": {"brain": brain},
            "cautious": {"brain": brain, "caution": CAUTION},
            "guarded": {"brain": brain, "guard": Guard()},
            "dwa": {"brain": None, "controller": DynamicWindow()},
            "oracle": {"brain": None, "controller": presets.crowd_teacher()},
            "tracking": {"brain": None, "controller": presets.crowd_teacher(predict=TRACKING)},
        }
        task = bar.add_task(
            f"{seconds / 60:.0f} simulated minutes in the crowd", total=len(controllers)
        )
        metrics, trails = {}, {}
        for name, driver in controllers.items():
            sim = Simulator(world, seed=ctx.seed)
            watch = Watch(sim)
            r = drive(
                sim,
                **driver,
                route=corridor_route(world),
                seconds=seconds,
                stop_on_collision=False,
                on_cycle=watch,
            )
            trails[name] = r.trajectory
            metrics[f"{name}_collisions"] = float(r.collisions)
            metrics[f"{name}_blind_collisions"] = float(watch.blind)
            metrics[f"{name}_passes"] = float(passes(r.trajectory[:, 0], world.size[0]))
            metrics[f"{name}_path_length"] = r.path_length
            metrics[f"{name}_min_clearance"] = r.min_clearance
            metrics[f"{name}_longest_stop"] = watch.longest
            if name == "guarded":
                metrics["guarded_vetoed_cycles"] = float(watch.vetoed)
            bar.advance(task)
    metrics["minutes"] = seconds / 60
    metrics["taught_samples"] = float(brain.samples)
    fig, axes = figure(ncols=1, width=9.0, height=3.0)
    draw_world(axes[0], world)
    for name in controllers:
        label = (
            f"{NAMES[name]}: {metrics[f'{name}_collisions']:.0f} collisions, "
            f"{metrics[f'{name}_passes']:.0f} passes (last minute shown)"
        )
        draw_trajectory(axes[0], trails[name][-600:], lw=0.7, label=label, color=None)
    axes[0].legend(fontsize=6, ncols=2, loc="upper center", bbox_to_anchor=(0.5, -0.45))
    axes[0].set_title(
        f"crowd, {seconds / 60:.0f} min (thesis: the learned navigator, no collision)", fontsize=8
    )
    plots = [save(fig, ctx.out / "crowd.png")]
    thesis = {"learned_collisions": 0.0}
    notes = {"learned_collisions": "thesis: no collision with the moving students"}
    return Report(metrics=metrics, thesis=thesis, notes=notes, plots=plots)
