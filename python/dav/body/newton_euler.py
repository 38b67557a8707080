"""Recursive Newton-Euler inverse dynamics of a D-H chain, in the base frame.

Outward, each link's angular velocity and acceleration and its centre of mass's acceleration
(joint i turns link i about z_{i-1} through o_{i-1}; the base accelerates upwards at -g0, so
gravity needs no term of its own); inward, the force and the moment about o_{i-1} that link
i-1 exerts on link i, whose component along z_{i-1} is the joint torque. The same torques as
the Lagrange-Euler model (:mod:`dav.body.dynamics`) by another road, in O(n).
"""

from __future__ import annotations

import numpy as np

from dav.body.dynamics import Dynamics


def inverse_dynamics(model: Dynamics, q, qd, qdd) -> np.ndarray:
    """tau = D(q) q'' + C(q, q') q' + g(q), by recursive Newton-Euler."""
    chain = model.chain
    q, qd, qdd = chain.values(q), chain.values(qd), chain.values(qdd)
    f = chain.frames_of(q)
    o, z, R = f[:, :3, 3], f[:, :3, 2], f[1:, :3, :3]
    n = chain.n
    omega, alpha = np.zeros(3), np.zeros(3)
    acc = -model.gravity  # of o_{i-1}
    r_c = np.empty((n, 3))
    a_c = np.empty((n, 3))
    w = np.empty((n, 3))
    dw = np.empty((n, 3))
    inertia = np.empty((n, 3, 3))
    for i, link in enumerate(model.links):
        alpha = alpha + qdd[i] * z[i] + qd[i] * np.cross(omega, z[i])
        omega = omega + qd[i] * z[i]
        r_c[i] = o[i + 1] + R[i] @ link.com
        rel = r_c[i] - o[i]
        a_c[i] = acc + np.cross(alpha, rel) + np.cross(omega, np.cross(omega, rel))
        arm = o[i + 1] - o[i]
        acc = acc + np.cross(alpha, arm) + np.cross(omega, np.cross(omega, arm))
        w[i], dw[i] = omega, alpha
        inertia[i] = R[i] @ link.inertia @ R[i].T
    tau = np.empty(n)
    force, moment = np.zeros(3), np.zeros(3)  # what link i+1 exerts on link i, at o_i
    for i in range(n - 1, -1, -1):
        m = model.links[i].mass
        f_i = force + m * a_c[i]
        moment = (
            moment
            + np.cross(o[i + 1] - o[i], force)
            + np.cross(r_c[i] - o[i], m * a_c[i])
            + inertia[i] @ dw[i]
            + np.cross(w[i], inertia[i] @ w[i])
        )
        force = f_i
        tau[i] = moment @ z[i]
    return tau
