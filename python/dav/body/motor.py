"""A geared DC motor (thesis 2.4.1, eqs. 2.19-2.26).

    tau_m = Ka i_a,  V_b = Kb theta_m',  V = R i_a + L i_a' + V_b,
    tau_m - n tau_L = Jm theta_m'' + Bm theta_m'                              (2.19)

with the gear ratio n = theta_L / theta_m (below 1 for a reduction). With the electrical time
constant L/R far below the mechanical one, L drops out (eq. 2.23), and at the joint shaft

    (Jm / n^2) theta_L'' + (Bm + Kb Ka / R) / n^2 theta_L' = Ka V / (n R) - tau_L    (2.26)

so a joint sees the reflected inertia Jm / n^2, the damping (Bm + Kb Ka / R) / n^2 and the
input torque u = Ka V / (n R) (eqs. 2.30, 2.31).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class DCMotor:
    ka: float  # torque constant, N m / A
    kb: float  # back-EMF constant, V s / rad
    r: float  # armature resistance, ohm
    l: float  # armature inductance, H  # noqa: E741
    jm: float  # rotor and gear inertia, kg m^2
    bm: float  # viscous friction of the rotor, N m s / rad
    n: float  # gear ratio theta_L / theta_m

    def __post_init__(self) -> None:
        for name in ("ka", "kb", "r", "jm", "n"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f"DCMotor.{name} must be positive, got {v}")
        for name in ("l", "bm"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v >= 0):
                raise ValueError(f"DCMotor.{name} must be >= 0, got {v}")

    @property
    def reflected_inertia(self) -> float:
        """Jm / n^2: the diagonal of J in eq. 2.30."""
        return self.jm / self.n**2

    @property
    def damping(self) -> float:
        """(Bm + Kb Ka / R) / n^2: the diagonal of B in eq. 2.30."""
        return (self.bm + self.kb * self.ka / self.r) / self.n**2

    def torque(self, volts):
        """u = Ka V / (n R) (eq. 2.31)."""
        return self.ka * np.asarray(volts) / (self.n * self.r)

    def volts(self, torque):
        """The voltage that gives the input torque ``torque``."""
        return np.asarray(torque) * self.n * self.r / self.ka

    @property
    def time_constant(self) -> float:
        """The mechanical time constant of eq. 2.23, Jm / (Bm + Ka Kb / R)."""
        return self.jm / (self.bm + self.ka * self.kb / self.r)

    def speed_step(self, volts: float, t) -> np.ndarray:
        """The rotor's speed after a voltage step from rest, unloaded, with L neglected
        (eq. 2.23): w_ss (1 - exp(-t / T))."""
        w_ss = (self.ka / self.r) * volts / (self.bm + self.ka * self.kb / self.r)
        return w_ss * (1.0 - np.exp(-np.asarray(t) / self.time_constant))

    def simulate(self, volts: float, seconds: float, dt: float, load: float = 0.0):
        """The full model of eq. 2.19 (with L) from rest: (times, rotor speeds, currents),
        integrated with the exact exponential of its linear 2 x 2 system."""
        if self.l == 0:
            raise ValueError("the full model needs an inductance L > 0")
        # x = (i, w): i' = (V - R i - Kb w) / L, w' = (Ka i - Bm w - n tau_L) / Jm
        A = np.array(
            [[-self.r / self.l, -self.kb / self.l], [self.ka / self.jm, -self.bm / self.jm]]
        )
        b = np.array([volts / self.l, -self.n * load / self.jm])
        steps = int(round(seconds / dt))
        vals, vecs = np.linalg.eig(A * dt)
        step = (vecs @ np.diag(np.exp(vals)) @ np.linalg.inv(vecs)).real
        forced = np.linalg.solve(A, b)  # the fixed point is -A^-1 b
        x = np.zeros(2)
        out = np.empty((steps + 1, 2))
        out[0] = x
        for k in range(steps):
            x = step @ (x + forced) - forced
            out[k + 1] = x
        return np.arange(steps + 1) * dt, out[:, 1], out[:, 0]
