"""The base's controller (thesis 2.5.3, Fig. 2.15) and the path following of 2.5.4.

Inner loop, feedback linearisation (eq. 2.55): tau = H ((B^T J0 B + M0) u + B^T J0 B' v) with
the minimum-norm distribution H = B (B^T B)^-1 (eq. 2.57), so that B^T H = I and tau is the
least-norm solution of B^T tau = F; the body then obeys v' = u (eq. 2.59). Eq. 2.58 adds a
term that pulls the joint rates back onto the distribution: the thesis adds it to H, which
would break B^T H = I, so here it is a torque, -K (I - B B^+) q', whose B^T-image is zero
(it changes nothing of F). Outer loop: eq. 2.60 on the output map z of eqs. 2.62-2.64 for a
circle, z = (|p - c|^2, |v|^2, omega), made linear by solving eq. 2.64 for the acceleration.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dav._core import base_follow, base_torques, circle_acceleration
from dav.body.base import angles
from dav.body.base_dynamics import BaseDynamics


@dataclass
class FeedbackLinearising:
    """Eqs. 2.55, 2.57 and, with ``k_perp`` > 0, the correction of eq. 2.58 (as a torque)."""

    model: BaseDynamics  # what the controller believes (nominal parameters)
    k_perp: float = 0.0

    def torques(self, phi, v, u, q_dot=None) -> np.ndarray:
        m = self.model
        q_dot = None if q_dot is None else tuple(np.asarray(q_dot, dtype=np.float64).tolist())
        return np.array(
            base_torques(
                m.geometry.dims,
                m.inertia.values,
                self.k_perp,
                angles(phi),
                tuple(v),
                tuple(u),
                q_dot,
            )
        )


@dataclass
class CirclePath:
    """Follows a circle (centre, radius) at a speed with the orientation held: eq. 2.60 on
    z = (|p - c|^2, |v|^2, omega), z_d = (R^2, speed^2, 0), inverted through eq. 2.64.

    From rest |v|^2 cannot be steered (its rate is 2 v . u): below ``start_speed`` the base
    accelerates along the tangent instead, at the gain of the speed loop."""

    centre: tuple[float, float]
    radius: float
    speed: float
    w_radius: float = 2.0  # rad/s: the bandwidths of eq. 2.61
    w_speed: float = 2.0
    w_turn: float = 4.0
    start_speed: float = 0.05

    @property
    def values(self) -> tuple[float, ...]:
        return (
            *self.centre,
            self.radius,
            self.speed,
            self.w_radius,
            self.w_speed,
            self.w_turn,
            self.start_speed,
        )

    def acceleration(self, pose, v_world, omega) -> np.ndarray:
        """(a_x, a_y, omega') in the world frame for the dead-reckoned pose and velocity."""
        return np.array(circle_acceleration(self.values, tuple(pose), tuple(v_world), omega))


def simulate(
    plant: BaseDynamics,
    inner: FeedbackLinearising,
    path: CirclePath,
    pose0,
    seconds: float,
    *,
    period: float = 0.01,
    substeps: int = 10,
    phi0=None,
    encoder_noise: float = 0.0,
    seed: int = 0,
    tyre: float | None = None,
) -> dict[str, np.ndarray]:
    """The closed loop of Fig. 2.15 from rest: every ``period`` the controller reads the
    encoders (q, q'), estimates v = B^+ q' (eq. 5.16, with Gaussian noise of ``encoder_noise``
    rad/s on q'), dead-reckons the pose and sets the torques, held while the plant is
    integrated in ``substeps`` steps. The plant rolls without slip, or with ``tyre`` (N s/m)
    on a viscous tyre at each contact (``dav_core::body::base``: the joint rates can then
    leave the distribution of eq. 2.7). Returns the true and dead-reckoned poses, the body
    velocities and the steering angles over time (Rust core)."""
    steps = int(round(seconds / period))
    noise = encoder_noise * np.random.default_rng(seed).normal(
        size=(steps if encoder_noise else 0, 8)
    )
    log = base_follow(
        plant.geometry.dims,
        plant.inertia.values,
        tyre,
        inner.model.geometry.dims,
        inner.model.inertia.values,
        inner.k_perp,
        path.values,
        tuple(float(c) for c in pose0),
        angles(np.zeros(4) if phi0 is None else phi0),
        steps,
        period,
        substeps,
        noise,
    )
    log["time"] = np.arange(steps + 1) * period
    return log
