"""IHDR on robot arms' inverse-dynamics streams (issue 17, item 2).

Two arms: the Puma 560 of the Robotics Toolbox for Python (``rtb.models.DH.Puma560``, its
friction included in ``rne``), a model no one here wrote, and Dav's own 7-joint arm
(``dav.body.model.dynamics("arm")``, the body's Newton-Euler). Smooth multi-sine joint
trajectories (three sines a joint, 0.1-0.5 Hz, about SARCOS's rhythmic movements), 50 of 10 s
at 100 Hz streamed in time order to learn, 10 others to test; input (q, q', q''), output the
joint torques (18 -> 6 for the Puma, 21 -> 7 for Dav's arm). Each streaming
learner learns one sample at a time (the MLP in mini-batches of 32 with ``partial_fit``, its
inputs and outputs scaled by the training set's statistics, a head start the others lack); the
batch references see all 50k samples at once. The score is the nMSE on the test trajectories,
the mean over the joints of MSE / variance. One core.

    python bench/ihdr_robot.py [--arms puma,dav] [--river-budget 60]
"""

from __future__ import annotations

import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"

import argparse  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
from _report import report  # noqa: E402

from dav.learn import IHDRRegressor  # noqa: E402

RATE, SECONDS = 100, 10.0


def puma():
    """(joints, inverse dynamics of a trajectory) of the Toolbox's Puma 560."""
    import roboticstoolbox as rtb

    arm = rtb.models.DH.Puma560()
    return 6, arm.rne


def dav_arm():
    """(joints, inverse dynamics of a trajectory) of Dav's arm."""
    from dav.body import model

    arm = model.dynamics("arm")
    return arm.n, lambda q, qd, qdd: np.array(
        [arm.inverse(*row) for row in zip(q, qd, qdd, strict=True)]
    )


ARMS = {"puma": puma, "dav": dav_arm}


def trajectories(arm, n: int, rng) -> tuple[np.ndarray, np.ndarray]:
    """n multi-sine trajectories of an arm: rows (q, q', q'') and the torques."""
    joints, inverse = arm
    t = np.arange(0, SECONDS, 1 / RATE)[:, None, None]  # (T, 1, 1)
    X, Y = [], []
    for _ in range(n):
        f = rng.uniform(0.1, 0.5, size=(1, joints, 3))
        a = rng.uniform(0.1, 0.4, size=(1, joints, 3))
        phase = rng.uniform(0, 2 * np.pi, size=(1, joints, 3))
        q0 = rng.uniform(-0.5, 0.5, size=joints)
        w = 2 * np.pi * f
        q = q0 + (a * np.sin(w * t + phase)).sum(-1)
        qd = (a * w * np.cos(w * t + phase)).sum(-1)
        qdd = (-a * w**2 * np.sin(w * t + phase)).sum(-1)
        X.append(np.hstack([q, qd, qdd]))
        Y.append(inverse(q, qd, qdd))
    return np.vstack(X), np.vstack(Y)


def nmse(Y, P) -> float:
    return float(np.mean(((P - Y) ** 2).mean(axis=0) / Y.var(axis=0)))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--river-budget", type=float, default=60.0, help="seconds for river's trees")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--arms", default="puma,dav", help=f"of {', '.join(ARMS)}")
    args = ap.parse_args()
    for name in args.arms.split(","):
        if name not in ARMS:
            ap.error(f"unknown arm {name!r}; choose from {', '.join(ARMS)}")
        compare(name, args)


def compare(name: str, args) -> None:
    arm = ARMS[name]()
    rng = np.random.default_rng(args.seed)
    X, Y = trajectories(arm, 50, rng)
    Xt, Yt = trajectories(arm, 10, rng)
    rows: dict[str, float | str] = {"train samples": len(X), "test samples": len(Xt)}
    rows["predict the mean"] = nmse(Yt, np.broadcast_to(Y.mean(axis=0), Yt.shape))
    for label, model in {
        "IHDR (relevance)": IHDRRegressor(),
        "IHDR (appendix A subspaces)": IHDRRegressor(relevance=False),
    }.items():
        t0 = time.perf_counter()
        model.partial_fit(X[:5000], Y[:5000])
        at_5k = nmse(Yt, model.predict(Xt))
        model.partial_fit(X[5000:], Y[5000:])
        rows[f"{label}: nMSE at 5k"] = at_5k
        rows[f"{label}: nMSE at 50k"] = nmse(Yt, model.predict(Xt))
        rows[f"{label}: us per sample"] = 1e6 * (time.perf_counter() - t0) / len(X)
    from sklearn.ensemble import HistGradientBoostingRegressor
    from sklearn.linear_model import LinearRegression
    from sklearn.multioutput import MultiOutputRegressor
    from sklearn.neighbors import KNeighborsRegressor
    from sklearn.neural_network import MLPRegressor
    from sklearn.preprocessing import StandardScaler

    scale = StandardScaler().fit(X)
    Xs, Xts = scale.transform(X), scale.transform(Xt)
    mlp = MLPRegressor(hidden_layer_sizes=(64, 64), random_state=args.seed)
    ys = StandardScaler().fit(Y)
    for i in range(0, len(X), 32):
        mlp.partial_fit(Xs[i : i + 32], ys.transform(Y[i : i + 32]))
    rows["MLP(64, 64), mini-batches of 32"] = nmse(Yt, ys.inverse_transform(mlp.predict(Xts)))
    rows["batch linear least squares"] = nmse(Yt, LinearRegression().fit(X, Y).predict(Xt))
    rows["batch 5-NN (scaled)"] = nmse(Yt, KNeighborsRegressor(5).fit(Xs, Y).predict(Xts))
    hgb = MultiOutputRegressor(HistGradientBoostingRegressor(random_state=args.seed))
    rows["batch histogram gradient boosting"] = nmse(Yt, hgb.fit(X, Y).predict(Xt))
    try:
        from river import preprocessing, tree
    except ImportError:
        rows["river HoeffdingTreeRegressor"] = "not installed (make bench)"
    else:
        models = [preprocessing.StandardScaler() | tree.HoeffdingTreeRegressor() for _ in Y.T]
        t0, seen = time.perf_counter(), 0
        for x, y in zip(X, Y, strict=True):
            if time.perf_counter() - t0 > args.river_budget:
                break
            xd = dict(enumerate(x))
            for m, yj in zip(models, y, strict=True):
                m.learn_one(xd, yj)
            seen += 1
        P = np.array([[m.predict_one(dict(enumerate(x))) for m in models] for x in Xt])
        rows[f"river HoeffdingTreeRegressor x {len(models)} ({seen // 1000}k samples)"] = nmse(
            Yt, P
        )
    title = f"{name} inverse dynamics, 50 trajectories streamed, 10 tested"
    report(rows, title, Path(f"results/bench/ihdr_robot_{name}.json"))


if __name__ == "__main__":
    main()
