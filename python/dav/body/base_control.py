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

import math
from dataclasses import dataclass

import numpy as np

from dav.body.base_dynamics import BaseDynamics


@dataclass
class FeedbackLinearising:
    """Eqs. 2.55, 2.57 and, with ``k_perp`` > 0, the correction of eq. 2.58 (as a torque)."""

    model: BaseDynamics  # what the controller believes (nominal parameters)
    k_perp: float = 0.0

    def torques(self, phi, v, u, q_dot=None) -> np.ndarray:
        B = self.model.geometry.jacobian(phi)
        F = self.model.mass(phi) @ u + self.model.bias(phi, v)
        H = B @ np.linalg.inv(B.T @ B)
        tau = H @ F
        if self.k_perp > 0 and q_dot is not None:
            perp = q_dot - B @ np.linalg.lstsq(B, q_dot, rcond=None)[0]
            tau = tau - self.k_perp * perp
        return tau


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

    def acceleration(self, pose, v_world, omega) -> np.ndarray:
        """(a_x, a_y, omega') in the world frame for the dead-reckoned pose and velocity."""
        d = np.asarray(pose[:2]) - self.centre
        z1 = float(d @ d)
        z1_dot = 2.0 * float(d @ v_world)
        speed2 = float(v_world @ v_world)
        a1 = -(self.w_radius**2) * (z1 - self.radius**2) - 2 * self.w_radius * z1_dot
        a2 = -self.w_speed * (speed2 - self.speed**2)
        a3 = -self.w_turn * omega
        tangent = np.array([-d[1], d[0]]) / max(math.hypot(*d), 1e-9)
        if speed2 < self.start_speed**2:
            if float(tangent @ v_world) < 0 or speed2 == 0:
                tangent = tangent if _heading_along(pose, tangent) else -tangent
            return np.array([*(self.w_speed * self.speed * tangent), a3])
        # eq. 2.64: 2 d . a + 2 |v|^2 = a1, 2 v . a = a2
        J = 2.0 * np.array([d, v_world])
        a_xy = np.linalg.solve(J, np.array([a1 - 2 * speed2, a2]))
        return np.array([*a_xy, a3])


def _heading_along(pose, direction) -> bool:
    return math.cos(pose[2]) * direction[0] + math.sin(pose[2]) * direction[1] >= 0


def rotation(psi: float) -> np.ndarray:
    c, s = math.cos(psi), math.sin(psi)
    return np.array([[c, -s], [s, c]])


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
) -> dict[str, np.ndarray]:
    """The closed loop of Fig. 2.15 from rest: every ``period`` the controller reads the
    encoders (q, q'), estimates v = B^+ q' (eq. 5.16, with Gaussian noise of ``encoder_noise``
    rad/s on q'), dead-reckons the pose and sets the torques, held while the plant is
    integrated in ``substeps`` steps. Returns the true and dead-reckoned poses, the body
    velocities and the steering angles over time."""
    rng = np.random.default_rng(seed)
    geometry = plant.geometry
    pose = np.array(pose0, dtype=np.float64)
    estimate = pose.copy()
    v = np.zeros(3)
    phi = np.zeros(4) if phi0 is None else np.array(phi0, dtype=np.float64)
    steps = int(round(seconds / period))
    h = period / substeps
    log = {k: np.empty((steps + 1, n)) for k, n in (("pose", 3), ("estimate", 3), ("v", 3))}
    log["phi"] = np.empty((steps + 1, 4))
    log["time"] = np.arange(steps + 1) * period
    for k in range(steps + 1):
        log["pose"][k], log["estimate"][k], log["v"][k], log["phi"][k] = pose, estimate, v, phi
        if k == steps:
            break
        q_dot = geometry.jacobian(phi) @ v + encoder_noise * rng.normal(size=8)
        v_hat = geometry.body_velocity(phi, q_dot)
        v_world = rotation(estimate[2]) @ v_hat[:2]
        a = path.acceleration(estimate, v_world, v_hat[2])
        # the world acceleration as the body's: a_w = R (v_b' + omega x v_b)
        u_xy = rotation(estimate[2]).T @ a[:2] - v_hat[2] * np.array([-v_hat[1], v_hat[0]])
        tau = inner.torques(phi, v_hat, np.array([*u_xy, a[2]]), q_dot)
        for _ in range(substeps):
            v = v + h * plant.acceleration(phi, v, tau)
            phi = geometry.steer(phi, v, h)
            pose[:2] += h * rotation(pose[2]) @ v[:2]
            pose[2] += h * v[2]
        estimate[:2] += period * rotation(estimate[2]) @ v_hat[:2]
        estimate[2] += period * v_hat[2]
    return log
