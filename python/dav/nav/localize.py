"""Pose estimation by an extended Kalman filter fusing odometry with beacons (thesis 5.5.3).

Prediction integrates the odometry velocity (eq. 5.16) with its noise; each (range, bearing)
observation is matched to the landmark it most likely is (nearest in Mahalanobis distance,
gated) and corrects the pose.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from dav.geometry import relative, wrap


@dataclass
class Noise:
    velocity: float = 0.05  # m/s, standard deviation of the odometry's v_x and v_y
    turn: float = 0.05  # rad/s, of omega
    range: float = 0.05  # m
    bearing: float = 0.01  # rad
    gate: float = 9.21  # chi-square, 2 dof, 99 %: observations farther are ignored


class PoseFilter:
    """EKF over (x, y, yaw) with known landmarks."""

    def __init__(
        self,
        pose,
        landmarks: np.ndarray,
        noise: Noise | None = None,
        covariance: np.ndarray | None = None,
    ):
        self.x = np.array(pose, dtype=np.float64)
        if self.x.shape != (3,) or not np.isfinite(self.x).all():
            raise ValueError(f"pose must be finite (x, y, yaw), got {pose}")
        self.P = np.diag([0.01, 0.01, 0.001]) if covariance is None else np.array(covariance)
        self.landmarks = np.asarray(landmarks, dtype=np.float64).reshape(-1, 2)
        self.noise = noise or Noise()

    def predict(self, velocity, dt: float) -> None:
        """Moves the estimate with the body velocity (v_x, v_y, omega) for dt seconds."""
        vx, vy, w = (float(c) for c in velocity)
        th = self.x[2]
        c, s = math.cos(th), math.sin(th)
        # First-order motion in the world frame and its Jacobians.
        self.x = self.x + np.array([(c * vx - s * vy) * dt, (s * vx + c * vy) * dt, w * dt])
        self.x[2] = wrap(self.x[2])
        G = np.array([[1, 0, (-s * vx - c * vy) * dt], [0, 1, (c * vx - s * vy) * dt], [0, 0, 1]])
        V = np.array([[c * dt, -s * dt, 0], [s * dt, c * dt, 0], [0, 0, dt]])
        n = self.noise
        M = np.diag([n.velocity**2, n.velocity**2, n.turn**2])
        self.P = G @ self.P @ G.T + V @ M @ V.T

    def _expected(self, m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        dx, dy = m[0] - self.x[0], m[1] - self.x[1]
        q = dx * dx + dy * dy
        r = math.sqrt(q)
        z = np.array([r, relative(math.atan2(dy, dx), self.x[2])])
        H = np.array([[-dx / r, -dy / r, 0.0], [dy / q, -dx / q, -1.0]])
        return z, H

    def update(self, observations: np.ndarray) -> int:
        """Corrects with (range, bearing) rows; returns how many were matched and used."""
        R = np.diag([self.noise.range**2, self.noise.bearing**2])
        used = 0
        for obs in np.asarray(observations, dtype=np.float64).reshape(-1, 2):
            best = None
            for m in self.landmarks:
                z, H = self._expected(m)
                innov = obs - z
                innov[1] = wrap(innov[1])
                S = H @ self.P @ H.T + R
                d2 = float(innov @ np.linalg.solve(S, innov))
                if best is None or d2 < best[0]:
                    best = (d2, innov, H, S)
            if best is None or best[0] > self.noise.gate:
                continue
            _, innov, H, S = best
            K = self.P @ H.T @ np.linalg.inv(S)
            self.x = self.x + K @ innov
            self.x[2] = wrap(self.x[2])
            self.P = (np.eye(3) - K @ H) @ self.P
            used += 1
        return used

    def error(self, true_pose) -> float:
        """Position error against the true pose (metres), for evaluation."""
        return float(math.hypot(self.x[0] - true_pose[0], self.x[1] - true_pose[1]))
