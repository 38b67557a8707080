"""Experiment ``base-circle`` (thesis 2.5.4, Fig. 2.16): the base follows a circle under the
feedback-linearising controller of Fig. 2.15, on encoders and dead reckoning only.

Parameters of 2.5.4 (r, a, b; m = 250 kg, I = 174.5 kg m^2, I_s = 0.0313, I_w = 0.005); 10 ms
sampling; start (0, 0.8 m, 90 deg) at rest; a circle of radius 5 m at 1 m/s with the
orientation held. The thesis gives no centre: (5, 0.8) puts the start on the circle with the
tangent along its heading. Its z_d = (25, 0.25, 0) has 0.25 for |v|^2, which is 0.5 m/s, not
the 1 m/s it states: we follow 1 m/s (z_d = (25, 1, 0)). Runs: (a) nominal; (b) mass and
inertias +100 % with the controller unchanged; (c) nominal with encoder noise, where the
dead-reckoned and the true pose part; (d) unsynchronised initial steering angles, with and
without the correction of eq. 2.58.
"""

from __future__ import annotations

import math

import numpy as np

from dav.body.base import CasterBase
from dav.body.base_control import CirclePath, FeedbackLinearising, simulate
from dav.body.base_dynamics import BaseDynamics, BaseInertia
from dav.experiments.runner import Context, Report
from dav.plotting import figure, save

CENTRE, RADIUS, SPEED = (5.0, 0.8), 5.0, 1.0
START = (0.0, 0.8, math.pi / 2)
SETTLE = 5.0  # s: errors are counted after it
NOISE = 0.05  # rad/s of encoder noise in run (c)
UNSYNCED = (0.9, -1.2, 2.0, -0.4)  # rad: the casters' angles at the start of run (d)


def radial_error(log) -> np.ndarray:
    p = log["pose"]
    return np.hypot(p[:, 0] - CENTRE[0], p[:, 1] - CENTRE[1]) - RADIUS


def aligned_after(log, geometry: CasterBase, tolerance: float = 0.05) -> float:
    """Seconds until every caster points within ``tolerance`` rad of the direction its pivot
    travels (where a trailing caster settles), counted while the base moves."""
    v, (px, py) = log["v"], geometry.pivots.T
    travel = np.arctan2(v[:, 1:2] + v[:, 2:3] * px, v[:, 0:1] - v[:, 2:3] * py)
    off = np.abs(np.angle(np.exp(1j * (log["phi"] - travel)))).max(axis=1)
    moving = np.hypot(v[:, 0], v[:, 1]) > 0.1
    late = np.flatnonzero((off > tolerance) | ~moving)
    return float(log["time"][min(late[-1] + 1, len(off) - 1)]) if len(late) else 0.0


def run(ctx: Context) -> Report:
    seconds = 15.0 if ctx.quick else 60.0
    geometry = CasterBase()
    nominal = BaseDynamics(geometry, BaseInertia())
    heavy = BaseDynamics(geometry, BaseInertia().scaled(2.0))
    path = CirclePath(CENTRE, RADIUS, SPEED)
    runs = {
        "nominal": (nominal, FeedbackLinearising(nominal), {}),
        "heavy": (heavy, FeedbackLinearising(nominal), {}),
        "noisy": (
            nominal,
            FeedbackLinearising(nominal),
            {"encoder_noise": NOISE, "seed": ctx.seed},
        ),
        "unsynced": (nominal, FeedbackLinearising(nominal), {"phi0": UNSYNCED}),
        "unsynced_corrected": (
            nominal,
            FeedbackLinearising(nominal, k_perp=5.0),
            {"phi0": UNSYNCED},
        ),
    }
    logs, metrics = {}, {}
    with ctx.progress() as bar:
        task = bar.add_task(f"{len(runs)} runs of {seconds:.0f} s at 10 ms", total=len(runs))
        for name, (plant, inner, options) in runs.items():
            logs[name] = simulate(plant, inner, path, START, seconds, **options)
            bar.advance(task)
    for name, log in logs.items():
        e, late = radial_error(log), log["time"] >= SETTLE
        metrics[f"{name}_rms_radial_error"] = float(np.sqrt(np.mean(e[late] ** 2)))
        metrics[f"{name}_max_radial_error"] = float(np.abs(e[late]).max())
        metrics[f"{name}_overshoot"] = float(max(0.0, e.max()))
    drift = logs["noisy"]["pose"][:, :2] - logs["noisy"]["estimate"][:, :2]
    metrics["noisy_dead_reckoning_drift"] = float(np.hypot(*drift[-1]))
    for name in ("unsynced", "unsynced_corrected"):
        metrics[f"{name}_aligned_after"] = aligned_after(logs[name], geometry)
    metrics["seconds"] = seconds
    plots = _plots(ctx, logs)
    thesis = {}
    notes = {
        "nominal_rms_radial_error": "target <= 0.02 m after the first 5 s (Fig. 2.16 a)",
        "heavy_rms_radial_error": "thesis: overshoot and a small stable deviation (Fig. 2.16 b)",
        "unsynced_corrected_aligned_after": "eq. 2.58 acts on q' off the distribution only",
    }
    return Report(metrics=metrics, thesis=thesis, notes=notes, plots=plots)


def _plots(ctx: Context, logs) -> list:
    fig, axes = figure(ncols=3, width=4.2, height=4.0)
    circle = np.linspace(0, 2 * np.pi, 400)
    for ax, name, title in zip(
        axes[:2], ("nominal", "heavy"), ("(a) nominal", "(b) mass and inertias +100 %"), strict=True
    ):
        ax.plot(
            CENTRE[0] + RADIUS * np.cos(circle),
            CENTRE[1] + RADIUS * np.sin(circle),
            "k-.",
            lw=0.8,
            label="desired path",
        )
        ax.plot(*logs[name]["pose"][:, :2].T, lw=1.2, label="actual path (true pose)")
        ax.set(xlabel="x (m)", ylabel="y (m)", title=f"{title} (Fig. 2.16)", aspect="equal")
        ax.legend(fontsize=7, loc="upper right")
    ax = axes[2]
    for name, label in (
        ("nominal", "nominal"),
        ("heavy", "+100 % mass"),
        ("noisy", "encoder noise"),
    ):
        ax.plot(logs[name]["time"], 100 * radial_error(logs[name]), label=label, lw=1)
    ax.set(
        xlabel="time (s)", ylabel="radial error (cm)", title="radial error (target: 2 cm nominal)"
    )
    ax.legend(fontsize=7)
    plots = [save(fig, ctx.out / "base_circle.png")]
    fig, (ax,) = figure(width=5.0, height=4.0)
    ax.plot(*logs["noisy"]["pose"][:, :2].T, lw=1, label="true pose")
    ax.plot(*logs["noisy"]["estimate"][:, :2].T, lw=1, ls="--", label="dead-reckoned pose")
    ax.set(
        xlabel="x (m)",
        ylabel="y (m)",
        aspect="equal",
        title=f"encoder noise {NOISE} rad/s: the dead-reckoned pose drifts",
    )
    ax.legend(fontsize=7)
    plots.append(save(fig, ctx.out / "dead_reckoning.png"))
    return plots
