"""The body's numeric core against Pinocchio and the Robotics Toolbox, from Python, one core.

Calls timed (median of repeats, microseconds per call, the same random configurations for all):
forward kinematics + geometric Jacobian of the 7-DOF arm (Table 2.4), its inverse dynamics by
recursive Newton-Euler, D(q), C(q, q') and g(q) of the upper body (torso, both arms, neck and
eye tilt: the 20-joint tree of ``dav body urdf``), and the 60 s of the base-circle run at
10 ms. Pinocchio's models come from our URDF (the arm: the left arm, every other joint locked);
the Toolbox's from our D-H rows (it has no tree dynamics for the URDF's branches). The
Toolbox's calls are timed over a twentieth of the states (they are slow).
Targets (issue 14): 5, 10, 50 us and 1 s.

    python bench/body.py [--calls 2000]
"""

from __future__ import annotations

import argparse
import math
import time
from pathlib import Path

import numpy as np
from _report import report

from dav.body import dynamics
from dav.body.base import CasterBase
from dav.body.base_control import CirclePath, FeedbackLinearising, simulate
from dav.body.base_dynamics import BaseDynamics, BaseInertia
from dav.body.urdf import to_urdf

RNG = np.random.default_rng(0)


def per_call(fn, args, repeats: int = 5) -> float:
    """Median over repeats of the mean microseconds per call over ``args``."""
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        for a in args:
            fn(*a)
        times.append((time.perf_counter() - t) / len(args) * 1e6)
    return float(np.median(times))


def pinocchio_arm(urdf: str):
    """Pinocchio's left arm: our URDF with every other joint locked at 0."""
    import pinocchio as pin

    full = pin.buildModelFromXML(urdf)
    arm = {f"left_arm_{i}" for i in range(1, 8)}
    locked = [full.getJointId(n) for n in full.names[1:] if n not in arm]
    model = pin.buildReducedModel(full, locked, np.zeros(full.nq))
    return pin, model, model.getFrameId("left_hand")


def rtb_arm(arm):
    import roboticstoolbox as rtb

    links = [
        rtb.RevoluteDH(a=link.a, alpha=link.alpha, d=link.d, m=k.mass, r=k.com, I=k.inertia)
        for link, k in zip(arm.tree.links, arm.links, strict=True)
    ]
    robot = rtb.DHRobot(links, gravity=-arm.gravity)
    return robot


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--calls", type=int, default=2000)
    ap.add_argument("--out", type=Path, default=Path("results/bench/body.json"))
    args = ap.parse_args()
    arm, upper = dynamics("arm"), dynamics("upper_body")
    qs = [tuple(RNG.uniform(-1.5, 1.5, 7) for _ in range(3)) for _ in range(args.calls)]
    qu = [tuple(RNG.uniform(-1.5, 1.5, 20) for _ in range(2)) for _ in range(args.calls)]
    chain = arm.tree
    rows = {
        "ours: arm fkine + Jacobian (us)": per_call(lambda q, *_: chain.fkine_jacobian(q), qs),
        "ours: arm RNE (us)": per_call(arm.inverse, qs),
        "ours: upper body D, C, g (us)": per_call(upper.terms, qu),
    }
    try:
        pin, model, frame = pinocchio_arm(to_urdf())
        data = model.createData()

        def pin_kin(q, *_):
            pin.framesForwardKinematics(model, data, q)
            return data.oMf[frame], pin.computeFrameJacobian(
                model, data, q, frame, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
            )

        umodel = pin.buildModelFromXML(to_urdf())
        udata = umodel.createData()
        order = [umodel.joints[umodel.getJointId(n)].idx_v for n in upper.tree.joints]
        quu = []
        for q, qd in qu:
            a, b = np.zeros(20), np.zeros(20)
            a[order], b[order] = q, qd
            quu.append((a, b))

        def pin_terms(q, qd):
            return (
                pin.crba(umodel, udata, q),
                pin.computeCoriolisMatrix(umodel, udata, q, qd),
                pin.computeGeneralizedGravity(umodel, udata, q),
            )

        rows |= {
            "pinocchio: arm fkine + Jacobian (us)": per_call(pin_kin, qs),
            "pinocchio: arm RNE (us)": per_call(lambda *a: pin.rnea(model, data, *a), qs),
            "pinocchio: upper body D, C, g (us)": per_call(pin_terms, quu),
        }
    except ImportError:
        rows["pinocchio"] = "not installed (make install-oracles)"
    try:
        robot = rtb_arm(arm)
        few = qs[: max(50, args.calls // 20)]
        rows |= {
            "toolbox: arm fkine + Jacobian (us)": per_call(
                lambda q, *_: (robot.fkine(q), robot.jacob0(q)), few
            ),
            "toolbox: arm RNE (us)": per_call(robot.rne, few),
        }
    except ImportError:
        rows["toolbox"] = "not installed (make install-oracles)"
    geometry = CasterBase()
    nominal = BaseDynamics(geometry, BaseInertia())
    path = CirclePath((5.0, 0.8), 5.0, 1.0)
    t = time.perf_counter()
    simulate(nominal, FeedbackLinearising(nominal), path, (0.0, 0.8, math.pi / 2), 60.0)
    rows["ours: base-circle 60 s at 10 ms (s)"] = time.perf_counter() - t
    for what in ("arm fkine + Jacobian", "arm RNE", "upper body D, C, g"):
        for peer in ("pinocchio", "toolbox"):
            key = f"{peer}: {what} (us)"
            if isinstance(rows.get(key), float):
                rows[f"{peer} / ours: {what}"] = rows[key] / rows[f"ours: {what} (us)"]
    report(rows, "the body's core against Pinocchio and the Robotics Toolbox", args.out)


if __name__ == "__main__":
    main()
