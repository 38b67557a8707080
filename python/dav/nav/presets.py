"""The named brains, teachers and planner that the experiments, ``dav train`` and
``dav navigate`` share, so that a brain taught by one is driven the way the others drive it.

Why each setting is what it is, with the ablations that chose it, is in
``docs/experiments/attention.md`` and ``docs/experiments/navigate.md``.
"""

from __future__ import annotations

from dav.nav.context import Context
from dav.nav.navigator import Brain, navigator_tree
from dav.nav.oracle import Oracle
from dav.nav.planner import CostWeights, GridPlanner
from dav.nav.yielding import YieldingTeacher
from dav.world.grid import rasterise
from dav.world.model import World
from dav.world.robot import RobotSpec

THRESHOLD = 2.0  # T of eq. 5.5, metres (the thesis gives none)
# The context's velocity part weighs less than its scan part (eq. 5.1 weighs every part alike):
# at weight 1 the velocity counts as much as the whole scan and the tree goes on doing what it
# does.
VELOCITY_WEIGHT = 0.2
# Prototypes a leaf of a navigator's tree holds before it splits (IHDR's n_f); smaller leaves
# drive worse (bench/barn_tuning.py).
LEAF_SIZE = 32
# s the crowd's teacher stands boxed in among people who wait for it before it turns its way
# out: "within seconds" (issue 13), set before any run and not tuned.
PATIENCE = 1.0
# How near the brain's own action must be to a chapter-5 teacher's to be let through: m/s and
# rad/s (the Oracle's defaults are 0.25 and 0.35).
LETS_THROUGH = {"tolerance_v": 0.15, "tolerance_omega": 0.2}
PLANNER_COSTS = CostWeights(beta=1.0, delta=0.05)  # eqs. 5.12-5.13: length and repulsion


def new_brain(
    attention: float | None,
    reach: float | None = None,
    leaf: int = LEAF_SIZE,
    weights: dict[str, float] | None = None,
    nearness: float = 0.0,
    widen: int = 0,
) -> Brain:
    """A navigation brain with nearest-prototype leaves of ``leaf`` prototypes: a teacher's
    actions are multimodal (an obstacle can be passed on either side) and a local regression
    would average the two ways into the obstacle; the thesis's retrieval likewise picks one
    primed context. ``weights`` changes the context parts' weights (eq. 5.1) and a ``nearness``
    p > 0 senses the scan as r^-p (see :class:`Context`), a ``widen`` k > 0 each reading as the
    nearest of the 2k + 1 beams around it (see :class:`Brain`)."""
    context = Context(weights={"v": VELOCITY_WEIGHT} | (weights or {}), nearness=nearness)
    tree = navigator_tree(n_f=leaf, leaf_model="nn")
    return Brain(tree=tree, attention=attention, context=context, reach=reach, widen=widen)


def avoidance_brain() -> Brain:
    """Example 1's brain (thesis 5.5.1): attention at T, no heading; sees the raw far readings."""
    return new_brain(THRESHOLD)


def goal_brain(nearness: float = 0.0, widen: int = 0) -> Brain:
    """Example 3's brain: goal headings in its context, and no reading beyond T. With nothing
    nearer than T, eq. 5.5 attends to every reading, and the raw scan of an open room lies far
    from every context taught in narrow scenes; cut at T, every open view is the same and the
    heading decides (a departure from eq. 5.5's all-far case). ``nearness`` and ``widen``: see
    :func:`new_brain`."""
    return new_brain(THRESHOLD, reach=THRESHOLD, nearness=nearness, widen=widen)


def avoidance_teacher(robot: RobotSpec | None = None) -> Oracle:
    """The teacher of obstacle avoidance: it keeps 0.5 m from what it sees, as the thesis's
    trainers kept objects out of the laser's blind spots (5.6), and leaves a learner room to
    err; its brains are not told the heading, so it turns on the spot to the open side, and
    goes on with a turn once begun (a teacher that reverses it as the view changes dithers on
    the spot, and so does the tree it teaches: ``bench/attention_levers.py``)."""
    return Oracle(
        robot or RobotSpec.dav(),
        margin=0.5,
        turn_to_heading=False,
        keep_turning=True,
        **LETS_THROUGH,
    )


def goal_teacher(robot: RobotSpec | None = None) -> Oracle:
    """The teacher of goal-directed driving: it keeps the oracle's 0.2 m, because goals lie
    near obstacles (Fig. 5.11) and a brain taught to keep 0.5 m stalls short of them."""
    return Oracle(robot or RobotSpec.dav(), **LETS_THROUGH)


def crowd_teacher(
    robot: RobotSpec | None = None, predict: float = 0.0, patience: float | None = PATIENCE
) -> YieldingTeacher:
    """The teacher among walking people (a fresh one per run: it remembers its scans). It keeps
    0.15 m, under the 0.2 m a side Dav has between the crowd's two lanes (the tuning split's
    choice over 0.1 and 0.2 m: the brain it teaches collides least alone), and leaves a person
    who stopped beside it; with ``predict`` > 0 it also yields to where a walker it tracks will
    be in the next ``predict`` seconds. The crowd's tuning split chose 0 for teaching: its people
    wait for the robot, and yields to a motion that a brain seeing one scan cannot see taught
    it stops that it kept (``bench/crowd_settings.py``). Boxed in among people who wait for it,
    it turns after ``patience`` seconds (None: it waits with them for ever)."""
    return YieldingTeacher(
        robot or RobotSpec.dav(), margin=0.15, predict=predict, patience=patience, **LETS_THROUGH
    )


def planner(
    world: World, *, unknown: bool = False, resolution: float = 0.1, inflation: float = 0.0
) -> GridPlanner:
    """The grid planner of 5.3 on the world's map (``unknown``: with the obstacles it does
    not know, as solid; ``inflation``: see :class:`GridPlanner`)."""
    grid = rasterise(world, resolution, unknown=unknown)
    return GridPlanner(grid, PLANNER_COSTS, inflation=inflation)
