"""Lagrange-Euler dynamics of a serial chain (thesis 2.3, eqs. 2.13-2.18).

    D(q) q'' + C(q, q') q' + g(q) = tau                                       (2.18)

D(q) = sum_i m_i Jv_i^T Jv_i + Jw_i^T R_i I_i R_i^T Jw_i (eq. 2.16), with the Jacobians of each
link's centre of mass of eq. 2.15; g(q) = dP/dq, the gradient of the potential energy
P = -sum_i m_i g0 . r_ci; C from the Christoffel symbols of D,

    C_kj = 1/2 sum_i (dD_kj/dq_i + dD_ki/dq_j - dD_ij/dq_k) q'_i,

so that D' - 2C is skew-symmetric. The derivatives dD/dq_i are taken by complex steps,
Im D(q + i h e_i) / h, exact to rounding (no subtraction, so h can be 1e-20), since every
operation on the way (the D-H transforms, products, cross products) is analytic.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from dav.body.chain import Chain

GRAVITY = (0.0, 0.0, -9.81)  # m/s^2, along the base frame's -z
STEP = 1e-20  # the complex step


@dataclass(frozen=True)
class LinkInertia:
    """A link's mass (kg), centre of mass in the link's frame i (m) and inertia tensor about
    that centre, in frame i (kg m^2)."""

    mass: float
    com: np.ndarray
    inertia: np.ndarray

    def __post_init__(self) -> None:
        com, inertia = np.asarray(self.com, float), np.asarray(self.inertia, float)
        if inertia.shape == (3,):
            inertia = np.diag(inertia)
        object.__setattr__(self, "com", com)
        object.__setattr__(self, "inertia", inertia)
        if not (np.isfinite(self.mass) and self.mass >= 0):
            raise ValueError(f"a link's mass must be finite and >= 0, got {self.mass}")
        if com.shape != (3,) or inertia.shape != (3, 3):
            raise ValueError("a link's centre of mass is 3 numbers, its inertia 3 or 3 x 3")
        if not np.allclose(inertia, inertia.T) or np.linalg.eigvalsh(inertia).min() < 0:
            raise ValueError("a link's inertia tensor must be symmetric positive semi-definite")


class Dynamics:
    """The dynamic model of a chain with one :class:`LinkInertia` per link."""

    def __init__(self, chain: Chain, links: Sequence[LinkInertia], gravity=GRAVITY):
        if len(links) != chain.n:
            raise ValueError(f"chain {chain.name!r} has {chain.n} links, got {len(links)}")
        self.chain, self.links = chain, tuple(links)
        self.gravity = np.asarray(gravity, dtype=np.float64)
        self._mass = np.array([k.mass for k in self.links])
        self._com = np.array([k.com for k in self.links])
        self._inertia = np.array([k.inertia for k in self.links])

    @property
    def n(self) -> int:
        return self.chain.n

    def _jacobians(self, q: np.ndarray):
        """(Jv, Jw, R) of every link's centre of mass: (n, 3, n), (n, 3, n), (n, 3, 3)."""
        f = self.chain.frames_of(q)
        o, z, R = f[:, :3, 3], f[:, :3, 2], f[1:, :3, :3]
        r_c = o[1:] + np.einsum("iab,ib->ia", R, self._com)
        n = self.n
        jv = np.zeros((n, 3, n), dtype=f.dtype)
        jw = np.zeros((n, 3, n), dtype=f.dtype)
        for i in range(n):
            jv[i, :, : i + 1] = np.cross(z[: i + 1], r_c[i] - o[: i + 1]).T
            jw[i, :, : i + 1] = z[: i + 1].T
        return jv, jw, R

    def _inertia_matrix(self, q: np.ndarray) -> np.ndarray:
        jv, jw, R = self._jacobians(q)
        world = np.einsum("iab,ibc,idc->iad", R, self._inertia, R)  # R_i I_i R_i^T
        linear = np.einsum("i,iak,iaj->kj", self._mass, jv, jv)
        angular = np.einsum("iak,iab,ibj->kj", jw, world, jw)
        return linear + angular

    def inertia(self, q) -> np.ndarray:
        """D(q), n x n (eq. 2.16)."""
        return self._inertia_matrix(self.chain.values(q))

    def inertia_derivatives(self, q) -> np.ndarray:
        """dD/dq_i for every i, (n, n, n), by complex steps."""
        q = self.chain.values(q)
        out = np.empty((self.n, self.n, self.n))
        for i in range(self.n):
            step = q.astype(complex)
            step[i] += 1j * STEP
            out[i] = self._inertia_matrix(step).imag / STEP
        return out

    def coriolis(self, q, qd) -> np.ndarray:
        """C(q, q'), n x n, from the Christoffel symbols of D (module docstring)."""
        qd = self.chain.values(qd)
        dD = self.inertia_derivatives(q)  # dD[i][k, j] = dD_kj / dq_i
        first = np.einsum("ikj,i->kj", dD, qd)
        second = np.einsum("jki,i->kj", dD, qd)
        third = np.einsum("kij,i->kj", dD, qd)
        return 0.5 * (first + second - third)

    def gravity_torques(self, q) -> np.ndarray:
        """g(q): the torques that hold the chain still against gravity."""
        jv, _, _ = self._jacobians(self.chain.values(q))
        return -np.einsum("i,a,iak->k", self._mass, self.gravity, jv)

    def potential(self, q) -> float:
        """P(q) = -sum_i m_i g0 . r_ci, zero at the base frame's origin."""
        f = self.chain.frames(q)
        r_c = f[1:, :3, 3] + np.einsum("iab,ib->ia", f[1:, :3, :3], self._com)
        return float(-np.einsum("i,a,ia->", self._mass, self.gravity, r_c))

    def kinetic(self, q, qd) -> float:
        """K = 1/2 q'^T D(q) q' (eq. 2.16)."""
        qd = self.chain.values(qd)
        return float(0.5 * qd @ self.inertia(q) @ qd)

    def inverse(self, q, qd, qdd) -> np.ndarray:
        """tau = D q'' + C q' + g (eq. 2.18)."""
        qd, qdd = self.chain.values(qd), self.chain.values(qdd)
        return self.inertia(q) @ qdd + self.coriolis(q, qd) @ qd + self.gravity_torques(q)

    def forward(self, q, qd, tau) -> np.ndarray:
        """q'' = D^-1 (tau - C q' - g)."""
        qd, tau = self.chain.values(qd), self.chain.values(tau)
        rhs = tau - self.coriolis(q, qd) @ qd - self.gravity_torques(q)
        return np.linalg.solve(self.inertia(q), rhs)
