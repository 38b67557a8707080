"""Kinematics of Dav's mobile base: four offset-steered casters (thesis 2.2.1, Figs. 2.4, 2.5).

Robot frame: x forward, y left, yaw counter-clockwise (REP 103). Body velocity
v = (v_x, v_y, omega). Caster i has its steering pivot at p_i on the corners of a square of
half-side ``a`` (1 front-left, 2 rear-left, 3 rear-right, 4 front-right), a wheel of radius
``r`` whose ground contact trails the pivot by the offset ``b``, a steering angle phi_i (the
wheel's heading in the robot frame) and a rolling angle rho_i.

Derivation (replacing the printed eqs. 2.4-2.8, which carry sign typos and leave out the
body's own rotation in the steering rate): the pivot moves with the body,
v_p = (v_x - omega p_y, v_y + omega p_x). The wheel's heading in the world turns at
omega + phi_dot, so its contact point c = p - b e(phi) moves with
v_c = v_p - b (omega + phi_dot) n(phi), where e = (cos phi, sin phi) is the rolling direction
and n = (-sin phi, cos phi) the axle direction. Rolling without slip, v_c . e = r rho_dot, and
no side slip, v_c . n = 0, give

    rho_dot = (v_p . e) / r,        phi_dot = (v_p . n) / b - omega,

that is q_dot = B(phi) v (eq. 2.7) with, per caster,

    [phi_dot]   [ -sin phi / b,  cos phi / b,  (p_x cos phi + p_y sin phi) / b - 1 ]
    [rho_dot] = [  cos phi / r,  sin phi / r,  (p_x sin phi - p_y cos phi) / r     ] v.

Odometry inverts it by least squares, v = (B^T B)^-1 B^T q_dot (eq. 5.16).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from dav._core import base_body_velocity, base_jacobian, base_jacobian_rate, base_steer


def angles(phi) -> tuple[float, float, float, float]:
    """The four steering angles, checked."""
    phi = np.asarray(phi, dtype=np.float64)
    if phi.shape != (4,) or not np.isfinite(phi).all():
        raise ValueError(f"phi must hold the 4 steering angles, got {phi.tolist()}")
    return tuple(phi.tolist())


@dataclass(frozen=True)
class CasterBase:
    """Geometry of the base; the defaults are Dav's (thesis 2.5.4)."""

    r: float = 0.0889
    a: float = 0.223
    b: float = 0.0508

    def __post_init__(self) -> None:
        for name in ("r", "a", "b"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value > 0):
                raise ValueError(f"CasterBase.{name} must be a positive length, got {value}")

    @cached_property
    def pivots(self) -> np.ndarray:
        """Pivot positions p_i (4 x 2) in the robot frame."""
        a = self.a
        return np.array([[a, a], [-a, a], [-a, -a], [a, -a]])

    @property
    def dims(self) -> tuple[float, float, float]:
        return (self.r, self.a, self.b)

    def jacobian(self, phi: np.ndarray) -> np.ndarray:
        """B(phi), 8 x 3, rows (phi_dot_1, rho_dot_1, ..., phi_dot_4, rho_dot_4) (eq. 2.7)."""
        return base_jacobian(self.dims, angles(phi))

    def joint_rates(self, phi: np.ndarray, v: np.ndarray) -> np.ndarray:
        """q_dot = B(phi) v."""
        return self.jacobian(phi) @ np.asarray(v, dtype=np.float64)

    def steer(self, phi: np.ndarray, v: np.ndarray, dt: float) -> np.ndarray:
        """The steering angles after dt seconds at body velocity v (phi_dot rows of eq. 2.7).

        The casters trail their pivots with a time constant b / |v_p| (50 ms at 1 m/s), far
        shorter than a 10 Hz control step, so the integration takes midpoint steps of at most
        half of it.
        """
        return np.array(base_steer(self.dims, angles(phi), tuple(v), dt))

    def body_velocity(self, phi: np.ndarray, q_dot: np.ndarray) -> np.ndarray:
        """Least-squares body velocity from joint rates, v = (B^T B)^-1 B^T q_dot (eq. 5.16)."""
        return np.array(base_body_velocity(self.dims, angles(phi), tuple(q_dot)))

    def jacobian_rate(self, phi: np.ndarray, v: np.ndarray) -> np.ndarray:
        """B' v along the motion, sum_k (dB/dphi_k v) phi_k' with phi' the steering rows of
        B v (eq. 2.51; each caster's rows depend on its own angle only), 8 values."""
        return np.array(base_jacobian_rate(self.dims, angles(phi), tuple(v)))

    def pfaffian(self, phi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(A, S) of eqs. 2.40-2.42 for q_v = (q, x): the constraints A q_v' = 0 with
        A = [I, -B] (8 x 11), and the basis of their null space S = [B; I] (11 x 3)."""
        B = self.jacobian(phi)
        return np.hstack([np.eye(8), -B]), np.vstack([B, np.eye(3)])
