"""How robust the scripted teacher is to errors in the actions it gives, and what that does to
the trees it teaches (the attention experiment's open problem).

A tree that imitates the teacher makes errors of its own (the leave-one-out error of omega is
about 0.3 rad/s); a teacher whose driving does not survive errors of that size cannot be
imitated well. The teacher drives ``corridor-obstacles`` from 20 random corridor starts for 3
minutes: as it is, with uniform noise of +-0.15 m/s and +-0.3 rad/s on every action it gives,
and with its actions a cycle late; then a teacher that, boxed in, keeps turning the way it
turns (and reverses only when the other way sweeps free and this one does not) instead of
turning towards the more open side, which flips while it turns. Then each teacher teaches an
attentive tree on ``scenarios-16`` as the experiment does (2,000 samples) and the tree wanders
from 40 starts. Last, the quick ``navigate`` and ``corner`` experiments with every teacher
steady (the one that teaches their brains and the one they compare with). About 7 minutes.

    python bench/teacher_noise.py
"""

from __future__ import annotations

import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"

from dataclasses import dataclass  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
from _report import report  # noqa: E402
from attention_capacity import wander  # noqa: E402

from dav.experiments import attention as at  # noqa: E402
from dav.experiments import corner, navigate  # noqa: E402
from dav.experiments.runner import Context  # noqa: E402
from dav.teach.oracle import Oracle  # noqa: E402
from dav.world import load_world  # noqa: E402

OPEN_SIDE = Oracle.spin  # the teacher's own choice, kept for when main() makes every one steady


@dataclass
class SteadyOracle(Oracle):
    """Boxed in, it keeps turning the way it turns: turning back and forth on the spot sweeps
    the square footprint's corners into what is near."""

    def spin(self, pts, ranges, bearings, velocity) -> np.ndarray:
        if abs(velocity[1]) <= 0.1:
            return OPEN_SIDE(self, pts, ranges, bearings, velocity)
        ways = np.array([self.omega_max, -self.omega_max])
        way = 0 if velocity[1] > 0 else 1
        free, _ = self._clearance(pts, np.zeros(2), ways, velocity)
        if free[1 - way] >= self.horizon > free[way]:
            way = 1 - way
        return np.array([0.0, ways[way]])


class Perturbed:
    """A teacher's actions with uniform noise (v, omega) and/or a delay of one cycle."""

    def __init__(self, teacher: Oracle, noise=(0.0, 0.0), late: bool = False, seed: int = 0):
        self.teacher, self.noise, self.late = teacher, np.asarray(noise), late
        self.rng, self.last = np.random.default_rng(seed), None

    def action(self, ranges, bearings, max_range, heading, velocity):
        a = self.teacher.action(ranges, bearings, max_range, heading, velocity)
        a = a + self.rng.uniform(-1, 1, 2) * self.noise
        a[0] = max(a[0], 0.0)
        if self.late:
            a, self.last = (a if self.last is None else self.last), a
        return a


def main() -> None:
    ctx = Context("teacher-noise", False, 0, Path("results/bench"))
    world = load_world("corridor-obstacles")
    tests = at.free_starts(world, 20, ctx.rng(7))
    teachers = {
        "teacher": at.TEACHER,
        "steady teacher": SteadyOracle(tolerance_v=0.15, tolerance_omega=0.2),
    }
    errors = {"": {}, ", noisy actions": {"noise": (0.15, 0.3)}, ", a cycle late": {"late": True}}
    rows = {}
    for name, teacher in teachers.items():
        for label, kw in errors.items():
            driver = Perturbed(teacher, **kw)
            rows[name + label] = wander(world, tests, brain=None, controller=driver)
            print(name + label, rows[name + label], flush=True)
    starts = at.free_starts(world, 40, ctx.rng(7))
    for name, teacher in teachers.items():
        brain = at.new_brain(at.THRESHOLD)
        at.teach([brain], ctx, 2000, teacher=teacher)
        key = f"attentive tree taught by the {name} on scenarios-16"
        rows[key] = wander(world, starts, brain=brain)
        print(key, rows[key], flush=True)
    Oracle.spin = SteadyOracle.spin  # every teacher the experiments make is steady from here
    for name, experiment in (("navigate", navigate), ("corner", corner)):
        out = ctx.out / f"teacher-noise-{name}"
        out.mkdir(parents=True, exist_ok=True)
        m = experiment.run(Context(name, True, 0, out)).metrics
        learned = {k: v for k, v in m.items() if k.startswith("learned_") and "_G" not in k}
        rows[f"quick {name}, steady teachers"] = ", ".join(
            f"{k}: {v:.2f}" for k, v in learned.items() if "pose_error" not in k
        )
        print(name, rows[f"quick {name}, steady teachers"], flush=True)
    report(rows, "the teacher under action errors", ctx.out / "teacher_noise.json")


if __name__ == "__main__":
    main()
