"""Dynamics of Dav's four-caster base (thesis 2.5.2, eqs. 2.44-2.50).

With the rolling constraints q' = B(phi) v, the kinetic energy of eq. 2.44 reduces to

    (B^T J0 B + M0) v' + B^T J0 B' v + c(v) = B^T tau                       (2.50)

with J0 = diag(I_s, I_w, ...) the steering and wheel inertias, M0 = diag(m, m, I) the platform,
tau the eight joint torques and B' v the rate of eq. 2.51. The velocity v = (v_x, v_y, omega)
is the body's, in its own frame (B relates it to the joint rates): the translational part then
carries c(v) = m omega (-v_y, v_x, 0), which eq. 2.50 leaves out; it vanishes when the
orientation is held, as in Fig. 2.16's run.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dav._core import base_mass_bias
from dav.body.base import CasterBase, angles


@dataclass(frozen=True)
class BaseInertia:
    """The thesis's figures (2.5.4): platform mass and inertia, each caster's steering and
    wheel inertias."""

    m: float = 250.0  # kg
    inertia: float = 174.5  # kg m^2, about the vertical axis
    i_s: float = 0.0313  # kg m^2, a caster's steering part about its pivot
    i_w: float = 0.005  # kg m^2, a wheel about its axle

    def __post_init__(self) -> None:
        for name in ("m", "inertia", "i_s", "i_w"):
            if not getattr(self, name) > 0:
                raise ValueError(f"BaseInertia.{name} must be positive, got {getattr(self, name)}")

    def scaled(self, factor: float) -> BaseInertia:
        """Every mass and inertia times ``factor`` (the +100 % case of Fig. 2.16 b: 2)."""
        return BaseInertia(*(factor * v for v in (self.m, self.inertia, self.i_s, self.i_w)))

    @property
    def values(self) -> tuple[float, float, float, float]:
        return (self.m, self.inertia, self.i_s, self.i_w)


@dataclass(frozen=True)
class BaseDynamics:
    geometry: CasterBase
    inertia: BaseInertia

    def mass(self, phi) -> np.ndarray:
        """B^T J0 B + M0 (3 x 3)."""
        return np.array(self._mass_bias(phi, (0.0, 0.0, 0.0))[0])

    def bias(self, phi, v) -> np.ndarray:
        """B^T J0 B' v + c(v): what the torques must supply besides the acceleration."""
        return np.array(self._mass_bias(phi, v)[1])

    def acceleration(self, phi, v, tau) -> np.ndarray:
        """v' from eq. 2.50 for the joint torques ``tau`` (8)."""
        M, bias = self._mass_bias(phi, v)
        B = self.geometry.jacobian(phi)
        return np.linalg.solve(M, B.T @ np.asarray(tau) - bias)

    def _mass_bias(self, phi, v):
        return base_mass_bias(self.geometry.dims, self.inertia.values, angles(phi), tuple(v))
