"""Joint-level control (thesis 2.4.2): independent PD (eq. 2.32) and PD with gravity
compensation and effective inertia (eqs. 2.33-2.35), on the arm with its motors (eq. 2.30):

    (D(q) + J) q'' + C(q, q') q' + B q' + g(q) = u

J and B are the motors' reflected inertias and damping (:mod:`dav.body.motor`). Plain PD must
hold gravity with an error, e = g / Kp at rest; compensating g(q) removes it (the thesis's
claim, measured by ``dav experiment joint-control``).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from dav.body.dynamics import Dynamics
from dav.body.motor import DCMotor


@dataclass
class Actuated:
    """A chain with a motor at every joint: the plant of eq. 2.30."""

    model: Dynamics
    motors: Sequence[DCMotor]

    def __post_init__(self) -> None:
        if len(self.motors) != self.model.n:
            raise ValueError(f"{self.model.n} joints need {self.model.n} motors")
        self.J = np.array([m.reflected_inertia for m in self.motors])
        self.B = np.array([m.damping for m in self.motors])

    def acceleration(self, q, qd, u) -> np.ndarray:
        """q'' from eq. 2.30; C q' + g by Newton-Euler with q'' = 0."""
        bias = self.model.inverse(q, qd, np.zeros(self.model.n))
        D = self.model.inertia(q) + np.diag(self.J)
        return np.linalg.solve(D, u - bias - self.B * qd)

    def effective_inertia(self, q) -> np.ndarray:
        """d_eff of eq. 2.35: d_kk(q) + Jm_k / n_k^2."""
        return np.diag(self.model.inertia(q)) + self.J


@dataclass
class JointPD:
    """u = -Kp (q - q_d) - Kd (q' - q'_d) (eq. 2.32)."""

    kp: np.ndarray
    kd: np.ndarray

    def __call__(self, plant: Actuated, q, qd, q_ref, qd_ref, qdd_ref) -> np.ndarray:
        return -self.kp * (q - q_ref) - self.kd * (qd - qd_ref)


@dataclass
class GravityPD(JointPD):
    """u = D_eff q''_d + g(q) - Kp (q - q_d) - Kd (q' - q'_d) (eqs. 2.33, 2.34).

    With ``damping_feedforward`` the motors' damping B q'_d is fed forward too: eq. 2.35
    counts it in the disturbance c_k, and behind a high reduction it is the largest one (the
    back-EMF's Ka Kb / R grows by 1 / n^2), so it leaves a lag of B q'_d / Kp otherwise."""

    damping_feedforward: bool = False

    def __call__(self, plant: Actuated, q, qd, q_ref, qd_ref, qdd_ref) -> np.ndarray:
        pd = super().__call__(plant, q, qd, q_ref, qd_ref, qdd_ref)
        u = plant.effective_inertia(q) * qdd_ref + plant.model.gravity_torques(q) + pd
        return u + plant.B * qd_ref if self.damping_feedforward else u


def gains(plant: Actuated, q, bandwidth: float, damping: float = 1.0):
    """(Kp, Kd) placing each joint's error dynamics d_eff e'' + (Kd + B) e' + Kp e = 0 (eq.
    2.35) at the natural frequency ``bandwidth`` (rad/s) with the damping ratio ``damping``
    (Kd no lower than 0: the motors' own damping may exceed what the ratio asks)."""
    d_eff = plant.effective_inertia(q)
    kp = d_eff * bandwidth**2
    kd = np.maximum(2 * damping * bandwidth * d_eff - plant.B, 0.0)
    return kp, kd


Reference = Callable[[float], tuple[np.ndarray, np.ndarray, np.ndarray]]


def track(plant: Actuated, law, reference: Reference, seconds: float, dt: float = 1e-3):
    """Simulates the closed loop from rest on the reference (semi-implicit Euler, ``dt``);
    returns (times, q, reference q) as arrays."""
    steps = int(round(seconds / dt))
    q, _, _ = reference(0.0)
    q, qd = q.copy(), np.zeros(plant.model.n)
    times = np.arange(steps + 1) * dt
    qs, refs = np.empty((steps + 1, plant.model.n)), np.empty((steps + 1, plant.model.n))
    qs[0], refs[0] = q, q
    for k in range(steps):
        q_ref, qd_ref, qdd_ref = reference(times[k])
        u = law(plant, q, qd, q_ref, qd_ref, qdd_ref)
        qd = qd + dt * plant.acceleration(q, qd, u)
        q = q + dt * qd
        qs[k + 1], refs[k + 1] = q, reference(times[k + 1])[0]
    return times, qs, refs
