"""Experiment ``joint-control`` (thesis 2.4.2): the arm's joints under PD (eq. 2.32) and PD
with gravity compensation (eqs. 2.33-2.35), holding a pose and tracking a slow reference.

The 7-DOF arm (Table 2.4, the assumed inertias and motors of ``dav/body/data/dav.yaml``) starts
at rest on its reference: held at q0, then q0 + 0.3 (1 - cos 0.3 t) rad on every joint. The
gains place each joint's error dynamics (eq. 2.35) at 20 rad/s, critically damped where the
motors' own damping allows. Reported: the RMS error after the first 2 s of each run, for PD,
the thesis's gravity-compensated law, and that law with the motors' damping fed forward.
"""

from __future__ import annotations

import numpy as np

from dav.body import dynamics
from dav.body.control import Actuated, GravityPD, JointPD, gains, track
from dav.body.model import motors
from dav.experiments.runner import Context, Report
from dav.plotting import figure, save

Q0 = np.array([0.3, 0.9, -0.4, -1.0, 0.5, 0.6, -0.2])  # rad: the arm out to the side, bent
AMPLITUDE, RATE = 0.3, 0.3  # rad, rad/s: slow, as the thesis's law assumes
BANDWIDTH = 20.0  # rad/s


def references():
    def hold(t):
        return Q0, np.zeros(7), np.zeros(7)

    def move(t):
        c, s = np.cos(RATE * t), np.sin(RATE * t)
        a = np.full(7, AMPLITUDE)
        return Q0 + a * (1 - c), a * RATE * s, a * RATE**2 * c

    return {"hold": hold, "move": move}


def laws(plant: Actuated) -> dict:
    kp, kd = gains(plant, Q0, BANDWIDTH)
    return {
        "pd": JointPD(kp, kd),
        "gravity_pd": GravityPD(kp, kd),
        "gravity_pd_damping": GravityPD(kp, kd, damping_feedforward=True),
    }


NAMES = {
    "pd": "PD (eq. 2.32)",
    "gravity_pd": "PD + gravity (eq. 2.33)",
    "gravity_pd_damping": "+ damping fed forward (ours)",
}


def run(ctx: Context) -> Report:
    plant = Actuated(dynamics("arm"), motors("arm"))
    seconds = 3.0 if ctx.quick else 8.0
    metrics: dict[str, float] = {}
    runs = {}
    with ctx.progress() as bar:
        task = bar.add_task("simulating the arm at 500 Hz", total=6)
        for ref_name, ref in references().items():
            for law_name, law in laws(plant).items():
                t, q, r = track(plant, law, ref, seconds, dt=2e-3)
                late = t >= 2.0
                err = np.linalg.norm(q - r, axis=1)
                metrics[f"{ref_name}_{law_name}_rms_error"] = float(
                    np.sqrt(np.mean(err[late] ** 2))
                )
                metrics[f"{ref_name}_{law_name}_max_error"] = float(err[late].max())
                runs[(ref_name, law_name)] = (t, err)
                bar.advance(task)
    kp, _ = gains(plant, Q0, BANDWIDTH)
    metrics["hold_pd_predicted_error"] = float(np.linalg.norm(plant.model.gravity_torques(Q0) / kp))
    fig, axes = figure(ncols=2, width=5.0, height=3.6)
    for ax, ref_name in zip(axes, ("hold", "move"), strict=True):
        for law_name, label in NAMES.items():
            t, err = runs[(ref_name, law_name)]
            ax.semilogy(t, np.maximum(err, 1e-7), label=label)
        ax.set(xlabel="time (s)", ylabel="|q - q_d| over the 7 joints (rad)")
        ax.set_title(
            {"hold": "holding q0", "move": "tracking q0 + 0.3 (1 - cos 0.3 t)"}[ref_name]
            + "\n(thesis: PD keeps an error under gravity, the compensated law converges)",
            fontsize=8,
        )
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    plots = [save(fig, ctx.out / "joint_errors.png")]
    notes = {
        "hold_pd_rms_error": "thesis: a stable error that balances gravity (g / Kp)",
        "hold_gravity_pd_rms_error": "thesis: converges (eq. 2.35 without disturbance)",
    }
    return Report(metrics=metrics, thesis={}, notes=notes, plots=plots)
