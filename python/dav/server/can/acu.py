"""Simulated ACUs (thesis 2.6.1) and the body they drive.

:class:`BodyPlant` is the body the ACUs move, stepped at 1 kHz in real time: the upper body's
20 joints (torso, arms, neck, eye tilt) by the tree's Lagrange-Euler dynamics with their
motors (eq. 2.30); the joints the dynamic model leaves out (eye pans, mouth, brows, fingers)
each as its motor on an assumed small load, decoupled (a placeholder: no figures exist); the
base's wheel joints are the world simulator's, read-only here (the base is driven by its
velocity device, whose controller of Fig. 2.15 stands in for the base ACUs' servo).

Every period the plant asks each :class:`SimulatedAcu` for its joints' torques: the ACU's
independent joint PD of eq. 2.32 on the setpoints it last received (u = -Kp (q - q_d) -
Kd (q' - q'_d); in velocity mode -Kd (q' - q'_d); off, 0), gains placing each joint at
20 rad/s, critically damped (eq. 2.35). An ACU knows only its own joints, so it cannot
compensate gravity: a held arm sags by g / Kp, as plain PD does in ``joint-control``. Its
own thread reads setpoints from its bus and sends feedback (position, velocity, armature
current) at ``feedback_rate``.
"""

from __future__ import annotations

import math
import threading
import time

import can
import numpy as np

from dav.body import model
from dav.body.control import Actuated, gains
from dav.server.can.bus import CanNetwork
from dav.server.can.layout import OFF, POSITION, VELOCITY, Acu, layout
from dav.server.lifecycle import Worker

BANDWIDTH = 20.0  # rad/s, as the joint-control experiment's
PLACEHOLDER_LOAD = 2e-3  # kg m^2 on each joint outside the dynamic model (assumed)
WRAP = 2147.483648  # rad: the feedback's position field wraps here


class BodyPlant(Worker):
    """The joints of :func:`dav.body.model.joints`, simulated (see the module docstring);
    ``robot`` (a :class:`~dav.server.hardware.SimulatedRobot`) supplies the wheels."""

    thread_name = "body-1kHz"

    def __init__(self, robot=None, *, dt: float = 1e-3):
        super().__init__()
        self.names = list(model.joints())
        self.index = {n: k for k, n in enumerate(self.names)}
        self.robot, self.dt = robot, dt
        n = len(self.names)
        self.q, self.qd, self.u = np.zeros(n), np.zeros(n), np.zeros(n)
        self.time, self.steps = 0.0, 0
        arm = model.motors("arm")
        tree = model.dynamics("upper_body")
        self.tree_joints = np.array([self.index[j] for j in tree.tree.joints])
        self.motors = {j: arm[int(j[-1]) - 1] if "_arm_" in j else arm[0] for j in tree.tree.joints}
        self.plant = Actuated(tree, [self.motors[j] for j in tree.tree.joints])
        self.base = np.array([k for k, j in enumerate(self.names) if j.startswith("base_")])
        tree_set = set(self.tree_joints) | set(self.base)
        self.loose = np.array([k for k in range(n) if k not in tree_set])
        for k in self.loose:
            self.motors[self.names[k]] = arm[-1]
        wrist = arm[-1]
        self.loose_inertia = wrist.reflected_inertia + PLACEHOLDER_LOAD
        self.loose_damping = wrist.damping
        limits = model.joints()
        self.lower = np.array([limits[j].lower for j in self.names])
        self.upper = np.array([limits[j].upper for j in self.names])
        kp, kd = np.zeros(n), np.zeros(n)
        kp[self.tree_joints], kd[self.tree_joints] = gains(self.plant, np.zeros(20), BANDWIDTH)
        kp[self.loose] = self.loose_inertia * BANDWIDTH**2
        kd[self.loose] = max(2 * BANDWIDTH * self.loose_inertia - self.loose_damping, 0.0)
        self.kp, self.kd = kp, kd
        self.acus: list[SimulatedAcu] = []
        self.lock = threading.Lock()

    def current(self, k: int) -> float:
        """The armature current (A) behind joint k's torque: i = n u / Ka (eqs. 2.19, 2.26)."""
        m = self.motors.get(self.names[k])
        return 0.0 if m is None else m.n * self.u[k] / m.ka

    def step(self) -> None:
        """One 1 ms period: every ACU's law, then the joints' motion (semi-implicit Euler)."""
        with self.lock:
            for acu in self.acus:
                acu.control(self)
            t, dt = self.tree_joints, self.dt
            qdd = self.plant.acceleration(self.q[t], self.qd[t], self.u[t])
            self.qd[t] += dt * qdd
            loose = self.loose
            self.qd[loose] += (
                dt * (self.u[loose] - self.loose_damping * self.qd[loose]) / (self.loose_inertia)
            )
            self.q += dt * self.qd
            stops = (self.q < self.lower) | (self.q > self.upper)
            stops[self.base] = False
            self.q[stops] = np.clip(self.q[stops], self.lower[stops], self.upper[stops])
            self.qd[stops] = 0.0
            if self.robot is not None:
                last = self.robot.last
                b = self.base
                self.qd[b] = last.q_dot
                self.q[b[0::2]] = last.phi
                self.q[b[1::2]] = (self.q[b[1::2]] + dt * last.q_dot[1::2] + WRAP) % (
                    2 * WRAP
                ) - WRAP
            self.time += dt
            self.steps += 1

    def run(self) -> None:
        """Real time at 1 kHz: each wake-up runs the periods that have fallen due (a thread
        cannot sleep a millisecond exactly; the servo's period stays 1 ms of plant time)."""
        start = time.monotonic()
        while not self.stopping.wait(0.002):
            due = int((time.monotonic() - start) / self.dt)
            for _ in range(min(due - self.steps, 50)):  # behind by > 50 ms: let it slip
                self.step()
            if due - self.steps > 50:
                self.steps = due


class SimulatedAcu(Worker):
    """One ACU on its bus: holds the last setpoint of each of its joints (mode, position,
    velocity), and in its own thread receives setpoints and sends feedback."""

    def __init__(self, acu: Acu, network: CanNetwork, plant: BodyPlant, *, feedback_rate=100.0):
        super().__init__()
        self.thread_name = acu.name
        if not 0 < feedback_rate <= 1000:
            raise ValueError(f"ACU feedback rate must be in (0, 1000] Hz, got {feedback_rate}")
        self.acu, self.plant, self.feedback_rate = acu, plant, feedback_rate
        self.layout = layout()
        self.joints = np.array([plant.index[j] for j in acu.joints])
        wheel = [j.startswith("base_roll") for j in acu.joints]
        self.mode = np.where(wheel, VELOCITY, OFF)
        self.q_ref, self.qd_ref = np.zeros(len(acu.joints)), np.zeros(len(acu.joints))
        self.driven = not acu.joints[0].startswith("base_")
        ids = [self.layout.setpoint[j].frame_id for j in acu.joints]
        self.port = network.open(acu.bus, ids)
        self.received = 0
        plant.acus.append(self)

    def control(self, plant: BodyPlant) -> None:
        """Eq. 2.32 for this ACU's joints (called by the plant, under its lock)."""
        if not self.driven:
            return
        k = self.joints
        e = np.where(self.mode == POSITION, plant.q[k] - self.q_ref, 0.0)
        u = -plant.kp[k] * e - plant.kd[k] * (plant.qd[k] - self.qd_ref)
        plant.u[k] = np.where(self.mode == OFF, 0.0, u)

    def setpoint(self, message: can.Message) -> None:
        joint, _ = self.layout.joint_of(message.arbitration_id)
        m = self.layout.setpoint[joint]
        values = m.decode(message.data, decode_choices=False)
        i = self.acu.joints.index(joint)
        with self.plant.lock:
            self.mode[i] = int(values["Mode"])
            self.q_ref[i], self.qd_ref[i] = values["Position"], values["Velocity"]
        self.received += 1

    def feedback(self) -> None:
        with self.plant.lock:
            q, qd = self.plant.q[self.joints].copy(), self.plant.qd[self.joints].copy()
            current = [self.plant.current(k) for k in self.joints]
        for j, p, v, i in zip(self.acu.joints, q, qd, current, strict=True):
            m = self.layout.feedback[j]
            data = m.encode(
                {"Position": p, "Velocity": _clip(v), "Current": _clip(i)}, scaling=True
            )
            self.port.send(can.Message(arbitration_id=m.frame_id, data=data, is_extended_id=False))

    def stop(self) -> None:
        super().stop()
        self.port.close()

    def run(self) -> None:
        period = 1.0 / self.feedback_rate
        due = time.monotonic() + period
        while not self.stopping.is_set():
            message = self.port.recv(timeout=max(0.0, due - time.monotonic()))
            if message is not None:
                self.setpoint(message)
            if time.monotonic() >= due:
                self.feedback()
                due = max(due + period, time.monotonic())


def _clip(v: float, limit: float = 32.767) -> float:
    return math.copysign(min(abs(v), limit), v)
