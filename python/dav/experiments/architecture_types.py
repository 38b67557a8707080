"""Experiment ``architecture-types``: the claims of thesis chapter 3, measured (3.3, 3.5.5).

The thesis leaves its architecture "yet to be implemented and tested"; here four small tasks put
each claim to one agent of :mod:`dav.learn.architecture` against one without the part the claim
is about. No learner setting was tuned: every part runs with its defaults, the tasks' sizes were
fixed before the first run, and each figure is the mean over ``TRIALS`` trials of their own seeds.

* **theorem**: Theorem 3.3.1. A sensor of two attention squares of ``D`` elements; one holds an
  element of a class C (``M`` prototypes plus noise), the other an ever-new background drawn
  uniformly with ``spread`` times the prototypes' range. Type-1 learns the label from the whole
  frame; Type-2 saccades (attends square 0, then 1, an internal action it is taught) and is
  taught the label where C is and "no output" where it is not. Accuracy on frames never seen
  after N taught frames, for a background as wide as the classes and three times wider.
* **rehearsal**: Type-3/4. A robot a distance d from a wall picks a step from {0, 0.1, 0.2,
  0.3} m each cycle; moving is innately good (+ the distance moved), contact innately bad (-1);
  episodes of ten cycles start 0.5-1 m away. Type-2 must execute an action to value it; Type-3
  adds the release gate (holds actions valued below -0.5); Type-4 rehearses each step, primes
  the sensation it would bring and declines those that prime contact.
* **delayed**: the value system's update queue. A chain of ``CHAIN`` states (one-hot sensations),
  three actions each, one right; a wrong action restarts the chain, and the only reward is +1 at
  its end (SAIL's action chains, thesis [131]). Cycles until every link's right action is the
  uniquely best valued, for several queue lengths, with and without per-cycle bootstrapping.
* **levels**: Type-6. Two sensors of ``D`` elements, each showing one of ``M`` classes with noise;
  the task's answer is (a + b) mod M, which needs both. Two levels (a lower system per sensor,
  taught its class; a higher one on their primed contexts, taught the answer) against one level
  on the whole input taught the answer, over the same taught examples.
"""

from __future__ import annotations

import math

import numpy as np

from dav.experiments.runner import Context, Report
from dav.learn.architecture import Levels, build
from dav.learn.sensory import AttentionSelector
from dav.learn.value import ValueSystem
from dav.plotting import figure, save

D, M = 16, 4  # attention-square size and classes (theorem); levels use D_LEVEL, M
D_LEVEL, NOISE = 12, 0.3
STEPS = np.array([[0.0], [0.1], [0.2], [0.3]])  # the rehearsal robot's repertoire (m)
CHAIN, CHOICES = 6, 3
TRIALS = 5


def _first_reaching(curve: dict[int, float], level: float) -> float:
    """The fewest taught examples of the curve at which accuracy reaches ``level`` (nan: never)."""
    return next((float(n) for n, acc in sorted(curve.items()) if acc >= level), math.nan)


# -- Theorem 3.3.1 ---------------------------------------------------------------------------


def theorem_trial(
    seed, kind: int, spread: float, checkpoints, tests: int = 200
) -> dict[int, float]:
    """Accuracy of a Type-``kind`` agent (1 or 2) after each checkpoint's number of frames."""
    rng = np.random.default_rng(seed)
    protos = rng.uniform(0.0, 1.0, size=(M, D))
    eye = np.eye(M)

    def frame():
        c, square = rng.integers(M), rng.integers(2)
        element = protos[c] + 0.05 * rng.normal(size=D)
        background = rng.uniform(0.0, spread, size=D)
        return np.concatenate([element, background][:: 1 - 2 * square]), c, square

    squares = AttentionSelector(2 * D, [range(D), range(D, 2 * D)])
    agent = build(1, 2 * D, M) if kind == 1 else build(2, 2 * D, M, attention=squares)
    test = [frame() for _ in range(tests)]
    curve, taught, saccades = {}, 0, []
    for n in checkpoints:
        for _ in range(n - taught):
            x, c, square = frame()
            if kind == 1:
                agent.step(x, action=eye[c])
            else:  # a taught saccade: attend 0 (chosen the cycle before), then 1
                for fixation in (0, 1):
                    lesson = eye[c] if fixation == square else np.zeros(M)
                    agent.step(x, action=lesson, attention=1 - fixation)
        taught = n
        answers = [_classify(agent, kind, x) for x, _, _ in test]
        curve[n] = float(np.mean([a == c for (a, _), (_, c, _) in zip(answers, test, strict=True)]))
        saccades = [s for _, s in answers]
    return curve, float(np.mean(saccades))


def _classify(agent, kind: int, x) -> tuple[int, float]:
    """Type-1's label; Type-2's from the fixation (its own saccade) that answers the loudest,
    with the share of its two fixations after which it chose the other square."""
    if kind == 1:
        return int(np.argmax(agent.step(x, learn=False).action)), 1.0
    answers, moved = [], 0
    for _ in range(2):
        attended = agent.attending
        step = agent.step(x, learn=False)
        answers.append(step.action)
        moved += step.attention != attended
    return int(np.argmax(max(answers, key=np.max))), moved / 2


# -- rehearsal -------------------------------------------------------------------------------


def contact(sensation) -> float:
    """The innate value of a sensation: touching the wall (range 0 or less) is bad."""
    return -1.0 if sensation[0] <= 0.0 else 0.0


def rehearsal_trial(seed, kind: int, episodes: int) -> dict[str, np.ndarray]:
    """Bumps and distance per episode of a Type-``kind`` (2, 3 or 4) robot at the wall."""
    rng = np.random.default_rng(seed)
    values = ValueSystem(gamma=0.5, queue=1, innate={"bump": -1.0, "moved": 1.0}, judge=contact)
    extra = {"release_value": -0.5} if kind >= 3 else {}
    agent = build(kind, 1, 1, values=values, repertoire=STEPS, seed=int(rng.integers(1 << 30)),
                  **extra)  # fmt: skip
    bumps, moved = np.zeros(episodes), np.zeros(episodes)
    for e in range(episodes):
        d, feel = rng.uniform(0.5, 1.0), None
        agent.new_episode()  # the teacher put it there
        for _ in range(10):
            step = agent.step([d], feel=feel)
            a = 0.0 if step.action is None else float(step.action[0])
            if a > d + 1e-12:  # contact: sensed (and felt) for a cycle, then carried back
                bumps[e] += 1
                moved[e] += d
                agent.step([0.0], feel={"bump": 1.0, "moved": 0.0})
                break
            d -= a
            moved[e] += a
            feel = {"bump": 0.0, "moved": a}
    return {"bumps": bumps, "moved": moved}


# -- delayed reward --------------------------------------------------------------------------


def chain_trial(seed, queue: int, bootstrap: bool, budget: int) -> float:
    """Cycles until every link of the chain has its right action uniquely best valued."""
    rng = np.random.default_rng(seed)
    right = rng.integers(CHOICES, size=CHAIN)
    values = ValueSystem(gamma=0.9, queue=queue, bootstrap=bootstrap)
    agent = build(1, CHAIN, 1, values=values, repertoire=np.arange(float(CHOICES))[:, None],
                  seed=int(rng.integers(1 << 30)))  # fmt: skip
    eye = np.eye(CHAIN)
    state, reward = 0, None
    for t in range(budget):
        a = int(agent.step(eye[state], reward=reward).action[0])
        reward = None
        state = state + 1 if a == right[state] else 0
        if state == CHAIN:
            reward, state = 1.0, 0
            agent.new_episode()
        if t % 25 == 0 and _learned(agent, right):
            return float(t)
    return math.nan


def _learned(agent, right) -> bool:
    eye = np.eye(CHAIN)
    for s in range(CHAIN):
        cands, _ = agent.candidates(eye[s], agent.last_context(eye[s]))
        best = max(c.value for c in cands)
        winners = [c for c in cands if c.value == best]
        if len(winners) > 1 or int(winners[0].action[0]) != right[s]:
            return False
    return True


# -- Type-6 ----------------------------------------------------------------------------------


def levels_trial(seed, two_levels: bool, checkpoints, tests: int = 300) -> dict[int, float]:
    rng = np.random.default_rng(seed)
    protos = rng.uniform(0.0, 1.0, size=(2, M, D_LEVEL))
    eye = np.eye(M)

    def sample():
        a, b = rng.integers(M, size=2)
        x = np.concatenate([protos[0, a], protos[1, b]]) + NOISE * rng.normal(size=2 * D_LEVEL)
        return x, a, b, (a + b) % M

    if two_levels:
        lower = [(build(1, D_LEVEL, M), range(D_LEVEL)),
                 (build(1, D_LEVEL, M), range(D_LEVEL, 2 * D_LEVEL))]  # fmt: skip
        agent = Levels(lower, build(1, 2 * M, M), 2 * D_LEVEL)
    else:
        agent = build(1, 2 * D_LEVEL, M)
    test = [sample() for _ in range(tests)]
    curve, taught = {}, 0
    for n in checkpoints:
        for _ in range(n - taught):
            x, a, b, y = sample()
            if two_levels:
                agent.step(x, actions=[eye[a], eye[b]], action=eye[y])
            else:
                agent.step(x, action=eye[y])
        taught = n
        answers = [
            agent.step(x, learn=False)[0] if two_levels else agent.step(x, learn=False).action
            for x, *_ in test
        ]
        curve[n] = float(
            np.mean([np.argmax(p) == y for p, (*_, y) in zip(answers, test, strict=True)])
        )
    return curve


# -- the experiment --------------------------------------------------------------------------


def run(ctx: Context) -> Report:
    trials = 2 if ctx.quick else TRIALS
    seeds = [[ctx.seed, i] for i in range(trials)]
    metrics: dict[str, float] = {}
    notes: dict[str, str] = {}
    plots = []

    # Theorem 3.3.1
    checkpoints = (5, 10, 20, 50, 100) if ctx.quick else (5, 10, 20, 50, 100, 200, 500)
    curves = {}
    with ctx.progress() as bar:
        task = bar.add_task("theorem 3.3.1", total=4 * trials)
        for spread in (1.0, 3.0):
            for kind in (1, 2):
                runs, saccades = [], []
                for s in seeds:
                    curve, kept = theorem_trial([*s, 1, int(spread)], kind, spread, checkpoints)
                    runs.append(curve)
                    saccades.append(kept)
                    bar.advance(task)
                mean = {n: float(np.mean([r[n] for r in runs])) for n in checkpoints}
                curves[spread, kind] = mean
                tag = f"theorem.spread{spread:g}.type{kind}"
                if kind == 2:
                    metrics[f"{tag}.saccades_kept"] = float(np.mean(saccades))
                metrics[f"{tag}.accuracy_at_{checkpoints[-1]}"] = mean[checkpoints[-1]]
                metrics[f"{tag}.accuracy_at_20"] = mean[20]
                metrics[f"{tag}.examples_to_0.9"] = _first_reaching(mean, 0.9)
    notes["theorem.spread3.type2.examples_to_0.9"] = "frames taught (two fixations each)"
    plots.append(_plot_theorem(ctx, curves, checkpoints))

    # rehearsal
    episodes = 40 if ctx.quick else 100
    tallies = {}
    for kind in (2, 3, 4):
        runs = [rehearsal_trial([*s, 2], kind, episodes) for s in seeds]
        bumps = np.mean([r["bumps"] for r in runs], axis=0)
        moved = np.mean([r["moved"] for r in runs], axis=0)
        tallies[kind] = bumps
        metrics[f"rehearsal.type{kind}.bumps"] = float(bumps.sum())
        metrics[f"rehearsal.type{kind}.bumps_first_20"] = float(bumps[:20].sum())
        metrics[f"rehearsal.type{kind}.metres_per_episode"] = float(moved.mean())
    notes["rehearsal.type4.bumps"] = f"over {episodes} episodes of 10 cycles"
    plots.append(_plot_rehearsal(ctx, tallies))

    # delayed reward through the queue
    budget = 6000 if ctx.quick else 20000
    settings = {"queue1": (1, False), "queue3": (3, False), f"queue{CHAIN}": (CHAIN, False),
                "queue1.bootstrap": (1, True)}  # fmt: skip
    learned = {}
    for name, (queue, bootstrap) in settings.items():
        runs = [chain_trial([*s, 3], queue, bootstrap, budget) for s in seeds]
        learned[name] = runs
        done = [r for r in runs if not math.isnan(r)]
        metrics[f"delayed.{name}.learned_share"] = len(done) / len(runs)
        metrics[f"delayed.{name}.cycles_median"] = float(np.median(done)) if done else math.nan
    notes[f"delayed.queue{CHAIN}.cycles_median"] = f"chain of {CHAIN}, budget {budget} cycles"
    plots.append(_plot_delayed(ctx, learned, budget))

    # Type-6
    checkpoints6 = (20, 50, 100, 200) if ctx.quick else (20, 50, 100, 200, 500, 1000, 2000)
    curves6 = {}
    for two in (False, True):
        runs = [levels_trial([*s, 4], two, checkpoints6) for s in seeds]
        mean = {n: float(np.mean([r[n] for r in runs])) for n in checkpoints6}
        curves6[two] = mean
        tag = "levels.two" if two else "levels.one"
        metrics[f"{tag}.accuracy_at_200"] = mean[200]
        metrics[f"{tag}.accuracy_at_{checkpoints6[-1]}"] = mean[checkpoints6[-1]]
        metrics[f"{tag}.examples_to_0.8"] = _first_reaching(mean, 0.8)
    plots.append(_plot_levels(ctx, curves6))
    return Report(metrics=metrics, thesis={}, notes=notes, plots=plots)


def _plot_theorem(ctx, curves, checkpoints):
    fig, axes = figure(ncols=2, width=4.5, height=3.6)
    for ax, spread in zip(axes, (1.0, 3.0), strict=True):
        for kind, style in ((1, "o--"), (2, "s-")):
            ax.semilogx(checkpoints, [curves[spread, kind][n] for n in checkpoints], style,
                        label=f"Type-{kind}")  # fmt: skip
        ax.set(title=f"background {spread:g}x the classes' range", xlabel="frames taught",
               ylabel="accuracy on new frames", ylim=(0, 1.02))  # fmt: skip
        ax.legend()
    return save(fig, ctx.out / "theorem.png")


def _plot_rehearsal(ctx, tallies):
    fig, (ax,) = figure()
    for kind, bumps in tallies.items():
        ax.plot(np.arange(1, len(bumps) + 1), np.cumsum(bumps), label=f"Type-{kind}")
    ax.set(xlabel="episode", ylabel="bumps so far (mean over trials)", title="rehearsal")
    ax.legend()
    return save(fig, ctx.out / "rehearsal.png")


def _plot_delayed(ctx, learned, budget):
    fig, (ax,) = figure()
    grid = np.linspace(0, budget, 200)
    for name, runs in learned.items():
        ax.plot(grid, [np.mean([not math.isnan(r) and r <= g for r in runs]) for g in grid],
                label=name)  # fmt: skip
    ax.set(xlabel="cycles", ylabel="share of trials learned", ylim=(0, 1.02),
           title=f"a chain of {CHAIN} rewarded at its end")  # fmt: skip
    ax.legend()
    return save(fig, ctx.out / "delayed.png")


def _plot_levels(ctx, curves):
    fig, (ax,) = figure()
    for two, style in ((False, "o--"), (True, "s-")):
        n = sorted(curves[two])
        ax.semilogx(n, [curves[two][k] for k in n], style,
                    label="two levels (Type-6)" if two else "one level")  # fmt: skip
    ax.set(xlabel="examples taught", ylabel="accuracy on new samples", ylim=(0, 1.02),
           title="(a + b) mod 4 from two sensors")  # fmt: skip
    ax.legend()
    return save(fig, ctx.out / "levels.png")
