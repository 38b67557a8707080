"""The architecture types 1-6 of thesis 3.3 as compositions of the sensorimotor parts.

Each type adds exactly what its definition adds (Fig. 3.3):

=====  ==========================================================================
Type   parts
=====  ==========================================================================
1      R (the regressor of Definition 3.3.3) and V (eq. 3.3): an observation-driven MDP
2      + T, the attention selector with its internal effector E_i1 (Def. 3.3.4)
3      + M, the action releaser with E_i2 (Def. 3.3.6)
4      + S_i, internal sensors of the internal actions, and the primed sensation (Def. 3.3.8)
5      + a developing sensory mapping and motor primitives (Def. 3.3.10: T, R, M and V
       all develop from the stream)
6      levels of Type-5 systems, the lower ones' primed contexts feeding the higher's input
       (Def. 3.3.11): :class:`Levels`
=====  ==========================================================================

The Dav architecture of 3.4 adds the priming mapping F and the gate keeper to any of them.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from dav.learn.ihdr import IHDRRegressor
from dav.learn.motor import Gate, MotorPrimitives, Offer, subsume
from dav.learn.sensorimotor import SensorimotorSystem, Step
from dav.learn.sensory import AttentionSelector, SensoryMapping
from dav.learn.value import ValueSystem

PARTS: dict[int, frozenset[str]] = {1: frozenset({"R", "V"})}
PARTS[2] = PARTS[1] | {"T"}
PARTS[3] = PARTS[2] | {"M"}
PARTS[4] = PARTS[3] | {"S_i"}
PARTS[5] = PARTS[4] | {"sensory mapping", "motor primitives"}


def build(
    kind: int,
    n_sensors: int,
    n_actions: int,
    *,
    attention: AttentionSelector | None = None,
    sensory: SensoryMapping | None = None,
    gate: Gate | None = None,
    primitives: MotorPrimitives | None = None,
    reality: IHDRRegressor | None = None,
    values: ValueSystem | None = None,
    **options,
) -> SensorimotorSystem:
    """A Type-``kind`` (1-5) sensorimotor system; the parts a type needs and is not given are
    made with their defaults (the whole input as the one admissible mask, a gate of thrust
    0.5, ten-frame primitives of three components); parts of higher types are refused.
    ``options`` go to :class:`SensorimotorSystem`."""
    if kind not in PARTS:
        raise ValueError(f"architecture types 1-5 are single systems, got {kind} (Type-6: Levels)")
    given = {"T": attention, "M": gate, "sensory mapping": sensory, "motor primitives": primitives}
    extra = sorted(
        name for name, part in given.items() if part is not None and name not in PARTS[kind]
    )
    if extra or (options.get("internal") and kind < 4):
        raise ValueError(f"a Type-{kind} architecture has no {', '.join(extra) or 'S_i'}")
    has = PARTS[kind]
    if "sensory mapping" in has and sensory is None:
        raise ValueError(
            "a Type-5 architecture needs its sensory mapping (its areas are the task's)"
        )
    sensed = sensory.n_outputs if sensory is not None else n_sensors
    if "T" in has and attention is None:
        attention = AttentionSelector(sensed, [range(sensed)])
    if "M" in has and gate is None:
        gate = Gate()
    if "motor primitives" in has and primitives is None:
        primitives = MotorPrimitives(n_actions)
    options["internal"] = "S_i" in has
    return SensorimotorSystem(
        n_sensors,
        n_actions,
        reality=reality,
        values=values,
        attention=attention,
        sensory=sensory,
        gate=gate,
        primitives=primitives,
        **options,
    )


class Levels:
    """Type-6: lower sensorimotor systems, each integrating a subset of the sensors, and a
    higher one whose input is their primed contexts (action and, if they prime it, sensation)
    followed by the sensors no lower level takes. Where both act on the effector, the higher
    level subsumes the lower ones (Fig. 3.19)."""

    def __init__(
        self,
        lower: Sequence[tuple[SensorimotorSystem, Sequence[int]]],
        higher: SensorimotorSystem,
        n_sensors: int,
    ):
        if not lower:
            raise ValueError("Type-6 needs at least one lower level")
        self.lower = [(s, np.asarray(idx, dtype=np.int64)) for s, idx in lower]
        taken = np.concatenate([idx for _, idx in self.lower])
        if taken.min() < 0 or taken.max() >= n_sensors:
            raise ValueError(f"a lower level takes sensors outside 0..{n_sensors - 1}")
        for s, idx in self.lower:
            if s.n_sensors != len(idx):
                raise ValueError(f"a lower level of {s.n_sensors} sensors is given {len(idx)}")
        self.rest = np.setdiff1d(np.arange(n_sensors), taken)
        width = sum(s.n_actions + (s.n_sensed if s.internal else 0) for s, _ in self.lower)
        if higher.n_sensors != width + len(self.rest):
            raise ValueError(
                f"the higher level must take {width + len(self.rest)} inputs "
                f"({width} primed, {len(self.rest)} sensors), not {higher.n_sensors}"
            )
        self.higher, self.n_sensors = higher, int(n_sensors)

    def step(self, x, *, actions: Sequence | None = None, action=None, learn: bool = True, **kw):
        """One cycle of every level: ``actions`` are the imposed actions of the lower levels
        (None where not imposed), ``action`` the higher one's; returns (the action that wins
        the effector, the higher level's step, the lower levels' steps)."""
        x = np.asarray(x, dtype=np.float64)
        if x.shape != (self.n_sensors,):
            raise ValueError(f"a sensation is {self.n_sensors} values, got shape {x.shape}")
        imposed = list(actions) if actions is not None else [None] * len(self.lower)
        if len(imposed) != len(self.lower):
            raise ValueError(f"{len(self.lower)} lower levels, {len(imposed)} imposed actions")
        steps: list[Step] = []
        primed = []
        for (system, idx), a in zip(self.lower, imposed, strict=True):
            st = system.step(x[idx], action=a, learn=learn)
            steps.append(st)
            primed.append(_primed_context(system, st))
        top = self.higher.step(np.concatenate([*primed, x[self.rest]]), action=action,
                               learn=learn, **kw)  # fmt: skip
        offers = [Offer(1, top.action, "higher")]
        offers += [Offer(0, st.action, f"lower {i}") for i, (st, (system, _)) in
                   enumerate(zip(steps, self.lower, strict=True))
                   if system.n_actions == self.higher.n_actions]  # fmt: skip
        won = subsume(offers)
        return (None if won is None else won.action), top, steps


def _primed_context(system: SensorimotorSystem, st: Step) -> np.ndarray:
    """What a lower level passes up: its primed action (zeros when held) and sensation."""
    chosen = st.chosen
    a = np.zeros(system.n_actions) if chosen is None else chosen.action
    if not system.internal:
        return a
    primed = None if chosen is None else chosen.sensation
    return np.concatenate([a, np.zeros(system.n_sensed) if primed is None else primed])
