"""A sensorimotor system (thesis 3.4, Fig. 3.9) and its cycle, the algorithm of 3.5.6.

Each mental cycle builds the last context l(t) from the sensation x(t) (through the sensory
mapping and the attention selected by the last internal action), retrieves primed contexts
from the reality mapping R (and the far ones from the priming mapping F), lets the value
system choose, lets the motor mapping gate and release, lets an imposed action override, and
learns. Which parts exist decides the architecture type (:mod:`dav.learn.architecture`).

Choices where 3.5.6 is open, each said once here:

* With a ``repertoire`` of admissible actions, a prototype of R carries a *primed list*
  (3.5.5): the actions taken in its context, each with a value keyed (prototype id, entry). An
  action joins the entry within ``action_radius`` (incremental vector quantisation, step 10)
  or becomes a new one; untried repertoire actions are candidates of value 0 (novelty); ties
  are broken at random. Without a repertoire (a continuous effector, a label), the candidates
  are the k nearest prototypes of R and their stored actions, and R's own estimate stands
  unless one is better valued (eq. 4.3): values that do not discriminate change nothing.
* A Type-4 agent rehearses every repertoire action instead: the held action is sensed by the
  internal sensor S_i3, R primes the sensation that would follow, and the candidate's value
  is the innate value of that primed sensation (``ValueSystem.judge``) plus the learned value
  of the matched prototype if that prototype holds this very action.
* Step 9 updates R with the executed primed context on every cycle (``self_training``) or only
  with imposed actions (the navigator of chapter 5, whose own actions would teach it nothing).
  A primed sensation is learned one cycle late, when the sensation it predicts arrives.
"""

from __future__ import annotations

import math
import time
from collections import deque
from collections.abc import Callable, Hashable, Sequence
from dataclasses import dataclass, field

import numpy as np

from dav.learn.ihdr import IHDRRegressor, PrimedContext
from dav.learn.motor import Gate, MotorPrimitives
from dav.learn.priming import PrimingMapping
from dav.learn.sensory import AttentionSelector, SensoryMapping
from dav.learn.value import ValueSystem


@dataclass
class Entry:
    """One primed context of a prototype's primed list."""

    action: np.ndarray
    n: int = 1


@dataclass
class Candidate:
    """A primed context the value system may choose."""

    action: np.ndarray
    key: Hashable | None  # its value's key; None: not in any list yet
    value: float = 0.0
    sensation: np.ndarray | None = None  # primed sensation (Type-4)
    source: str = "tree"  # "tree", "primed" (eq. 4.3), "list", "novel", "rehearsed"


@dataclass
class Step:
    """What one mental cycle did."""

    cycle: int
    context: np.ndarray  # l(t)
    action: np.ndarray | None  # the released external action; None: held
    chosen: Candidate | None  # the attended primed context p(t)
    thrust: np.ndarray | None  # per effector, when there is a gate
    attention: int | None  # internal action: the attention selection for the next cycle
    far: np.ndarray | None  # the far primed context from F
    imposed: bool
    primed: list[PrimedContext] = field(default_factory=list)


class SensorimotorSystem:
    """A sensorimotor system of ``n_sensors`` inputs and ``n_actions`` external effectors.

    Parameters
    ----------
    reality : IHDRRegressor or None
        The reality mapping R, learned in place; None takes ``IHDRRegressor()``.
    values : ValueSystem or None
        The innate value system V; None takes ``ValueSystem()``.
    attention : AttentionSelector or None
        T's selection effector (Type-2): an internal action (E_i1) picks one admissible mask
        of the (sensory-mapped) input for the next cycle.
    sensory : SensoryMapping or None
        A developing sensory mapping before the attention (Type-5).
    gate : Gate or None
        The motor mapping's action releaser M (Type-3): holds primed actions of low thrust,
        and any whose value is below ``release_value``.
    internal : bool
        Internal sensors S_i (Type-4): the last attention choice (S_i1), whether the last
        action was released (S_i2) and the rehearsed action (S_i3) enter l(t), and R primes
        the sensation as well as the action.
    primitives : MotorPrimitives or None
        Motor primitives practised from the executed actions (Type-5).
    priming : PrimingMapping or None
        The priming mapping F of the Dav architecture (3.4.3).
    gate_keeper : bool
        GK of Fig. 3.9: an internal action that, when set, holds the last context.
    repertoire : array of shape (m, n_actions) or None
        The effector's admissible actions: untried ones are candidates, rehearsed by Type-4.
    order : int
        k of Definition 3.3.3: the last k sensations and actions join l(t).
    """

    def __init__(
        self,
        n_sensors: int,
        n_actions: int,
        *,
        reality: IHDRRegressor | None = None,
        values: ValueSystem | None = None,
        attention: AttentionSelector | None = None,
        sensory: SensoryMapping | None = None,
        gate: Gate | None = None,
        release_value: float = -math.inf,
        internal: bool = False,
        primitives: MotorPrimitives | None = None,
        priming: PrimingMapping | None = None,
        gate_keeper: bool = False,
        repertoire=None,
        order: int = 0,
        k: int = 5,
        self_training: bool = True,
        action_radius: float = 1e-6,
        seed: int = 0,
    ):
        if n_sensors < 1 or n_actions < 1:
            raise ValueError(f"need sensors and effectors, got {n_sensors} and {n_actions}")
        if order < 0 or k < 1:
            raise ValueError(f"order must be >= 0 and k >= 1, got {order} and {k}")
        self.n_sensors, self.n_actions = int(n_sensors), int(n_actions)
        self.reality = reality if reality is not None else IHDRRegressor()
        self.values = values if values is not None else ValueSystem()
        self.sensory, self.attention, self.gate = sensory, attention, gate
        self.release_value, self.internal, self.primitives = release_value, internal, primitives
        self.priming, self.gate_keeper, self.order, self.k = priming, gate_keeper, order, k
        self.self_training, self.action_radius = self_training, float(action_radius)
        self.rng = np.random.default_rng(seed)
        self.repertoire = None if repertoire is None else np.atleast_2d(repertoire).astype(float)
        if self.repertoire is not None and self.repertoire.shape[1] != self.n_actions:
            raise ValueError(f"a repertoire action has {self.n_actions} values")
        if sensory is not None and sensory.n_inputs != self.n_sensors:
            raise ValueError(
                f"the sensory mapping takes {sensory.n_inputs} inputs, not {n_sensors}"
            )
        self.n_sensed = sensory.n_outputs if sensory is not None else self.n_sensors
        if getattr(attention, "dim", self.n_sensed) != self.n_sensed:
            raise ValueError(f"the attention masks {attention.dim} elements, not {self.n_sensed}")
        # a choice among several admissible masks is an internal action; a bottom-up one is not
        self.n_choices = len(attention) if attention is not None and len(attention) > 1 else 0
        self.lists: dict[int, list[Entry]] = {}
        self.cycle = 0
        self.attending = 0  # the internal attention action of the last cycle (unit delay)
        self.released = True
        self.holding = False  # the gate keeper's internal action of the last cycle
        self._history: deque[np.ndarray] = deque(maxlen=max(order, 1))
        self._last: np.ndarray | None = None
        self._pending: tuple[np.ndarray, np.ndarray] | None = None  # (l(t-1), output prefix)

    # -- the parts ------------------------------------------------------------------------------

    @property
    def parts(self) -> frozenset[str]:
        """Which components this system has (the names of Definitions 3.3.3-3.3.11)."""
        have = {
            "R": True,
            "V": True,
            "T": self.attention is not None,
            "M": self.gate is not None,
            "S_i": self.internal,
            "sensory mapping": self.sensory is not None,
            "motor primitives": self.primitives is not None,
            "F": self.priming is not None,
            "GK": self.gate_keeper,
        }
        return frozenset(k for k, v in have.items() if v)

    @property
    def n_internal_actions(self) -> int:
        return self.n_choices + int(self.gate_keeper)

    # -- sensing: steps 2 and 3 -----------------------------------------------------------------

    def sense(self, x, learn: bool = True) -> np.ndarray:
        """The sensation after the sensory mapping (developing it when ``learn``)."""
        x = np.asarray(x, dtype=np.float64)
        if x.shape != (self.n_sensors,) or not np.isfinite(x).all():
            raise ValueError(f"a sensation is {self.n_sensors} finite values, got {x.shape}")
        if self.sensory is None:
            return x
        return self.sensory.learn_one(x) if learn else self.sensory.transform(x)

    def last_context(self, s: np.ndarray, rehearsed=None) -> np.ndarray:
        """l(t) from the sensation s: attended, with the history of Definition 3.3.3 and, for a
        Type-4 system, the internal sensors (``rehearsed`` fills S_i3)."""
        if self.gate_keeper and self.holding and self._last is not None:
            return self._last
        parts = [s if self.attention is None else self.attention(s, self.attending)]
        if self.order:
            blank = np.zeros(self.n_sensed + self.n_actions)
            parts += list(self._history) + [blank] * (self.order - len(self._history))
        if self.internal:
            seen = np.zeros(self.n_choices)
            if len(seen):
                seen[self.attending] = 1.0
            held = np.zeros(self.n_actions) if rehearsed is None else np.asarray(rehearsed, float)
            parts += [seen, [float(self.released)], held]
        return np.concatenate(parts)

    # -- priming and choosing: steps 4 to 8 -----------------------------------------------------

    def _key(self, proto: int, action: np.ndarray) -> tuple[int, int] | None:
        for j, e in enumerate(self.lists.get(proto, [])):
            if np.max(np.abs(e.action - action)) <= self.action_radius:
                return (proto, j)
        return None

    def candidates(self, s: np.ndarray, last: np.ndarray, k: int | None = None):
        """The primed contexts to choose from (steps 4, 5), and R's k nearest prototypes."""
        primed = self.reality.retrieve(last, k or self.k) if self._fitted else []
        if self.internal and self.repertoire is not None:
            return [self._rehearse(s, a) for a in self.repertoire], primed
        out: list[Candidate] = []
        if primed:
            proto = primed[0].id
            for j, e in enumerate(self.lists.get(proto, [])):
                key = (proto, j)
                out.append(Candidate(e.action, key, self.values.value(key), None, "list"))
            if not out:
                chosen = self.values.select(primed)  # eq. 4.3; the matched one is queued
                y = self.reality.predict_one(last) if chosen is None else chosen.y
                value = self.values.value((chosen or primed[0]).id)
                source = "tree" if chosen is None else "primed"
                out.append(Candidate(y[: self.n_actions].copy(), primed[0].id, value, None, source))
        if self.repertoire is not None:
            tried = {c.key for c in out if c.source == "list"}
            for a in self.repertoire:
                if not primed or self._key(primed[0].id, a) not in tried:
                    out.append(Candidate(a.copy(), None, 0.0, None, "novel"))
        return out, primed

    def _rehearse(self, s: np.ndarray, action: np.ndarray) -> Candidate:
        """Type-4: the held action sensed through S_i3, its primed sensation and value. A
        learned value counts only if the matched prototype holds this very action: an action
        never taken in this context has the innate value of what it primes, nothing more."""
        if not self._fitted:
            return Candidate(action.copy(), None, 0.0, None, "rehearsed")
        rehearsed = self.last_context(s, action)
        sensation = self.reality.predict_one(rehearsed)[self.n_actions + self.n_internal_actions :]
        match = self.reality.retrieve(rehearsed, 1)[0]
        taken = np.max(np.abs(match.x[-self.n_actions :] - action)) <= self.action_radius
        key = match.id if taken else None
        return Candidate(action.copy(), key, self.values.worth(key, sensation), sensation,
                         "rehearsed")  # fmt: skip

    def choose(
        self, cands: Sequence[Candidate], primed
    ) -> tuple[Candidate | None, np.ndarray | None]:
        """Steps 5 and 8: the best valued candidate that M releases (ties at random), and the
        thrust of the last one the gate judged (None when it judged none: a gate of threshold 0
        holds nothing, so its thrust is not computed)."""
        order = sorted(cands, key=lambda c: (-c.value, self.rng.random()))
        thrust = None
        judging = self.gate is not None and self.gate.threshold > 0 and primed
        if judging:
            actions = np.array([p.y[: self.n_actions] for p in primed])
            distances = [p.distance for p in primed]
        for c in order:
            if c.value < self.release_value:
                break
            if not judging:
                return c, thrust
            passed, thrust = self.gate.passes(c.action, actions, distances)
            if passed.all():
                return c, thrust
        return (None, thrust) if self.gate is not None else (order[0] if order else None, thrust)

    def decide(self, last, k: int | None = None) -> tuple[Candidate | None, list[PrimedContext]]:
        """Steps 4-8 on a last context built outside (the navigator's eq. 5.1), from ``k``
        primed contexts (default the system's), queueing the matched prototype for the
        rewards to come; None before R has learned anything."""
        if not self._fitted:
            return None, []
        cands, primed = self.candidates(last, last, k)
        chosen, _ = self.choose(cands, primed)
        if chosen is not None and chosen.key is not None:
            self.values.observe(chosen.key)
        return chosen, primed

    def new_episode(self) -> None:
        """The next sensation is not the consequence of the last action (the teacher carried
        the robot elsewhere): the pending primed-sensation update and the history are dropped,
        so R does not learn a transition that never happened."""
        self._pending = None
        self._history.clear()

    # -- the cycle --------------------------------------------------------------------------------

    def step(
        self,
        x,
        *,
        action=None,
        attention: int | None = None,
        hold: bool | None = None,
        reward: float | None = None,
        feel: dict[str, float] | None = None,
        far: bool = False,
        learn: bool = True,
    ) -> Step:
        """One mental cycle (steps 2-13 of 3.5.6) on the sensation ``x``.

        ``action``, ``attention`` and ``hold`` are a teacher's imposed external action,
        attention choice and gate-keeper action (supervised override, step 9); ``reward`` and
        the internal sensors' readings ``feel`` judge what was done last cycle. ``far`` is the
        internal action of step 8 that gives the motor mapping the far primed context (F's)
        instead of the near one. ``learn=False`` performs without learning (a test frame)."""
        s = self.sense(x, learn)
        last = self.last_context(s)
        if learn and self._pending is not None:  # the primed sensation has arrived
            rehearsed, prefix = self._pending
            self.reality.learn_one(rehearsed, np.concatenate([prefix, s]))
            self.values.observe(self.reality.retrieve(rehearsed, 1)[0].id)
        rewarded = False
        if reward is not None and learn:
            self.values.reward(reward)
            rewarded = True
        if feel and learn:
            rewarded = bool(self.values.feel(feel)) or rewarded
        cands, primed = self.candidates(s, last)
        if learn and cands and not rewarded:
            self.values.propagate(max(c.value for c in cands))
        chosen, thrust = self.choose(cands, primed)
        primed_far = self.priming.prime(last) if self.priming is not None else None
        if far and primed_far is not None:  # F's output is (sensation, action) ahead
            n = self.n_sensed
            chosen = Candidate(primed_far[n:].copy(), None, 0.0, primed_far[:n].copy(), "far")
        y = None if chosen is None else chosen.action
        imposed = action is not None
        if imposed:
            y = np.asarray(action, dtype=np.float64)
            if y.shape != (self.n_actions,) or not np.isfinite(y).all():
                raise ValueError(f"an imposed action is {self.n_actions} finite values, got {y!r}")
        internal = self._internal_actions(last, attention, hold)
        if learn:
            self._learn(s, last, y, internal, chosen, imposed)
        if self.primitives is not None and y is not None:
            self.primitives.practise(y)
        self.attending = int(np.argmax(internal[: self.n_choices])) if self.n_choices else 0
        self.holding = bool(self.gate_keeper and internal[-1] > 0.5)
        self.released = y is not None
        if self.order:
            self._history.appendleft(
                np.concatenate([s, np.zeros(self.n_actions) if y is None else y])
            )
        self._last = last
        self.cycle += 1
        attending = self.attending if self.attention is not None else None
        return Step(self.cycle - 1, last, y, chosen, thrust, attending, primed_far, imposed, primed)

    def _internal_actions(self, last, attention, hold) -> np.ndarray:
        """Internal actions: the imposed ones, or those R primes for l(t)."""
        n_att = self.n_choices
        out = np.zeros(self.n_internal_actions)
        if self._fitted and len(out):
            out[:] = self.reality.predict_one(last)[self.n_actions : self.n_actions + len(out)]
        if attention is not None:
            if not 0 <= int(attention) < n_att:
                raise ValueError(f"attention choice {attention} is not one of 0..{n_att - 1}")
            out[:n_att] = 0.0
            out[int(attention)] = 1.0
        if hold is not None and self.gate_keeper:
            out[-1] = float(hold)
        return out

    def _learn(self, s, last, y, internal, chosen, imposed: bool) -> None:
        """Steps 9-12: R and F learn the executed primed context, the primed list takes the
        action, the value system queues it."""
        if y is None:
            self._pending = None
            return
        if self.priming is not None:
            self.priming.learn(last, np.concatenate([s, y]))
        if self.internal:  # R learns, and V queues, when the primed sensation arrives
            self._pending = (self.last_context(s, y), np.concatenate([y, internal]))
            return
        key = chosen.key if chosen is not None and not imposed else None
        if imposed or self.self_training:
            self.reality.learn_one(last, np.concatenate([y, internal]))
            key = self._remember(last, y) if self.repertoire is not None else None
        if key is not None:
            self.values.observe(key)

    @property
    def _fitted(self) -> bool:
        return hasattr(self.reality, "n_features_in_")

    def _remember(self, last, y) -> tuple[int, int]:
        """Step 10: the action joins the primed list of the prototype now matching l(t)."""
        proto = self.reality.retrieve(last, 1)[0].id
        key = self._key(proto, y)
        entries = self.lists.setdefault(proto, [])
        if key is None:
            entries.append(Entry(y.copy()))
            return (proto, len(entries) - 1)
        entries[key[1]].n += 1
        return key


@dataclass
class CycleReport:
    """How a run of mental cycles kept its period."""

    cycles: int
    period: float
    overruns: int
    busy_mean: float
    busy_max: float


class MentalCycle:
    """Runs a body at a fixed mental cycle (step 14): each cycle sleeps what is left of its
    period; a cycle that takes longer is an overrun, and the schedule restarts from it rather
    than rushing to catch up. ``clock`` and ``sleep`` are the time source (injectable)."""

    def __init__(self, period: float, clock: Callable[[], float] = time.monotonic,
                 sleep: Callable[[float], None] = time.sleep):  # fmt: skip
        if not (math.isfinite(period) and period > 0):
            raise ValueError(f"a mental cycle is a positive period, got {period}")
        self.period, self.clock, self.sleep = float(period), clock, sleep

    def run(self, body: Callable[[int], object], cycles: int) -> CycleReport:
        """Calls ``body(count)`` ``cycles`` times (or until it returns False)."""
        overruns, busy = 0, []
        deadline = self.clock() + self.period
        for count in range(int(cycles)):
            start = self.clock()
            more = body(count)
            now = self.clock()
            busy.append(now - start)
            if now > deadline:
                overruns += 1
                deadline = now + self.period
            else:
                self.sleep(deadline - now)
                deadline += self.period
            if more is False:
                break
        n = len(busy)
        mean = float(np.mean(busy)) if n else 0.0
        return CycleReport(n, self.period, overruns, mean, max(busy, default=0.0))
