"""Experiment ``base-circle`` (thesis 2.5.4, Fig. 2.16): the base follows a circle under the
feedback-linearising controller of Fig. 2.15, on encoders and dead reckoning only.

Parameters of 2.5.4 (r, a, b; m = 250 kg, I = 174.5 kg m^2, I_s = 0.0313, I_w = 0.005); 10 ms
sampling; start (0, 0.8 m, 90 deg) at rest; a circle of radius 5 m at 1 m/s with the
orientation held. The thesis gives no centre: (5, 0.8) puts the start on the circle with the
tangent along its heading. Its z_d = (25, 0.25, 0) has 0.25 for |v|^2, which is 0.5 m/s, not
the 1 m/s it states: we follow 1 m/s (z_d = (25, 1, 0)). Runs: (a) nominal; (b) mass and
inertias +100 % with the controller unchanged; (c) nominal with encoder noise, where the
dead-reckoned and the true pose part; (d) unsynchronised initial steering angles, with and
without the correction of eq. 2.58. Run (d) needs a plant whose joint rates can leave the
distribution of eq. 2.7 (in the rolling-without-slip plant they never do, and eq. 2.58 has
nothing to act on): the wheels roll on viscous tyres of ``TYRE`` N s/m (about the cornering
stiffness of a hard caster tyre, 5 kN/rad, at 1 m/s), integrated at 0.1 ms. Its gain
``K_PERP`` was chosen on other unsynchronised angles (``bench/base_circle_gain.py``, a tuning
split), below the sampled loop's bound 2 I_s / T = 6.3 N m s/rad (10 ms, I_s = 0.0313): at 20
the loop diverges.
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
TYRE = 5000.0  # N s/m: the compliant plant of run (d)
K_PERP = 6.0  # N m s/rad: eq. 2.58's gain in run (d), chosen by bench/base_circle_gain.py
TRANSIENT = 3.0  # s: the length of run (d)
CONVERGED = 0.01  # the off-distribution share of q' below which run (d) counts as converged


def radial_error(log) -> np.ndarray:
    p = log["pose"]
    return np.hypot(p[:, 0] - CENTRE[0], p[:, 1] - CENTRE[1]) - RADIUS


def off_distribution(log, geometry: CasterBase) -> np.ndarray:
    """|(I - B B^+) q'| / |q'| over time: the share of the joint rates that no body motion
    explains (Fig. 2.14)."""
    out = np.zeros(len(log["time"]))
    for k, (phi, q_dot) in enumerate(zip(log["phi"], log["q_dot"], strict=True)):
        size = np.linalg.norm(q_dot)
        if size > 1e-9:
            B = geometry.jacobian(phi)
            out[k] = np.linalg.norm(q_dot - B @ geometry.body_velocity(phi, q_dot)) / size
    return out


def converged_after(log, geometry: CasterBase) -> float:
    """Seconds until the off-distribution share stays below ``CONVERGED``."""
    late = np.flatnonzero(off_distribution(log, geometry) > CONVERGED)
    if not len(late):
        return 0.0
    return float(log["time"][min(late[-1] + 1, len(log["time"]) - 1)])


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
    }
    slipping = {"phi0": UNSYNCED, "tyre": TYRE, "substeps": 100, "seconds": TRANSIENT}
    runs["unsynced"] = (nominal, FeedbackLinearising(nominal), slipping)
    runs["unsynced_corrected"] = (nominal, FeedbackLinearising(nominal, k_perp=K_PERP), slipping)
    logs, metrics = {}, {}
    with ctx.progress() as bar:
        task = bar.add_task(f"{len(runs)} runs of {seconds:.0f} s at 10 ms", total=len(runs))
        for name, (plant, inner, options) in runs.items():
            options = {"seconds": seconds} | options
            logs[name] = simulate(plant, inner, path, START, **options)
            bar.advance(task)
    for name in ("nominal", "heavy", "noisy"):
        log = logs[name]
        e, late = radial_error(log), log["time"] >= SETTLE
        metrics[f"{name}_rms_radial_error"] = float(np.sqrt(np.mean(e[late] ** 2)))
        metrics[f"{name}_max_radial_error"] = float(np.abs(e[late]).max())
        metrics[f"{name}_overshoot"] = float(max(0.0, e.max()))
    drift = logs["noisy"]["pose"][:, :2] - logs["noisy"]["estimate"][:, :2]
    metrics["noisy_dead_reckoning_drift"] = float(np.hypot(*drift[-1]))
    for name in ("unsynced", "unsynced_corrected"):
        log = logs[name]
        metrics[f"{name}_converged_after"] = converged_after(log, geometry)
        metrics[f"{name}_off_distribution_integral"] = float(
            np.sum(off_distribution(log, geometry)) * (log["time"][1] - log["time"][0])
        )
        slip = log["pose"][-1, :2] - log["estimate"][-1, :2]
        metrics[f"{name}_dead_reckoning_drift"] = float(np.hypot(*slip))
    metrics["seconds"] = seconds
    plots = _plots(ctx, logs) + [_transient_plot(ctx, logs, geometry)]
    thesis = {}
    notes = {
        "nominal_rms_radial_error": "target <= 0.02 m after the first 5 s (Fig. 2.16 a)",
        "heavy_rms_radial_error": "thesis: overshoot and a small stable deviation (Fig. 2.16 b)",
        "unsynced_corrected_converged_after": "target <= 1 s, and faster than without eq. 2.58",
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


def _transient_plot(ctx: Context, logs, geometry: CasterBase):
    """Run (d): the off-distribution share, the steering angles, and how far the
    dead-reckoned pose parts from the true one while the tyres slip."""
    fig, axes = figure(ncols=3, width=4.2, height=3.8)
    runs = (("unsynced", "without eq. 2.58"), ("unsynced_corrected", f"K = {K_PERP:g}"))
    for name, label in runs:
        log = logs[name]
        axes[0].plot(log["time"], 100 * off_distribution(log, geometry), label=label, lw=1.2)
        axes[1].plot(log["time"], log["phi"], lw=1, ls="-" if name == "unsynced" else "--")
    axes[0].axhline(100 * CONVERGED, color="k", lw=0.6, ls=":")
    axes[0].set(
        xlabel="time (s)",
        ylabel="|q'_perp| / |q'| (%)",
        xlim=(0, 1),
        yscale="log",
        title="joint rates off the distribution",
    )
    axes[0].legend(fontsize=7)
    axes[1].set(
        xlabel="time (s)",
        ylabel="steering angles (rad)",
        xlim=(0, 1),
        title="casters from unsynchronised (solid: without)",
    )
    for name, label in runs:
        log = logs[name]
        gap = np.hypot(*(log["pose"][:, :2] - log["estimate"][:, :2]).T)
        axes[2].plot(log["time"], 100 * gap, label=label, lw=1.2)
    axes[2].set(
        xlabel="time (s)",
        ylabel="|true - dead-reckoned| (cm)",
        title="the tyres slip: dead reckoning parts from the truth",
    )
    axes[2].legend(fontsize=7)
    return save(fig, ctx.out / "unsynced.png")
