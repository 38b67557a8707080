"""Dav's CAN layout, read from ``dav/server/data/dav.dbc`` with cantools: the ACUs, the bus
each sits on (the nodes' ``Bus`` attribute), the joints each controls (the feedback messages
it sends), and per joint its setpoint and feedback messages.

Setpoint (CANPC -> ACU): Position (rad, 1e-6), Velocity (rad/s, 1e-3), Mode (0 off,
1 position, 2 velocity). Feedback (ACU -> CANPC): Position, Velocity, Current (A, 1e-3).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache
from importlib.resources import files

import cantools

OFF, POSITION, VELOCITY = 0, 1, 2


@dataclass(frozen=True)
class Acu:
    name: str
    bus: int
    joints: tuple[str, ...]


@dataclass(frozen=True)
class Layout:
    """The whole layout; ``setpoint[j]`` and ``feedback[j]`` are joint j's messages."""

    database: cantools.database.can.Database
    acus: dict[str, Acu]
    setpoint: dict[str, cantools.database.can.Message]
    feedback: dict[str, cantools.database.can.Message]
    bitrate: int
    ids: dict[int, tuple[str, str]]  # frame id -> (joint, "setpoint" | "feedback")

    def acu(self, name: str) -> Acu:
        if name not in self.acus:
            raise ValueError(f"no ACU {name!r}; Dav's ACUs: {', '.join(self.acus)}")
        return self.acus[name]

    def joint_of(self, frame_id: int) -> tuple[str, str] | None:
        """(joint, "setpoint" | "feedback") of a frame id, or None for a foreign frame."""
        return self.ids.get(frame_id)


@cache
def layout() -> Layout:
    text = files("dav.server").joinpath("data", "dav.dbc").read_text()
    db = cantools.database.load_string(text, database_format="dbc")
    setpoint, feedback, owned = {}, {}, {}
    for m in db.messages:
        kind, joint = m.name.split("_", 1)
        if kind == "Setpoint":
            setpoint[joint] = m
        else:
            feedback[joint] = m
            owned.setdefault(m.senders[0], []).append((m.frame_id, joint))
    acus = {}
    for node in db.nodes:
        if node.name in owned:
            bus = int(node.dbc.attributes["Bus"].value)
            acus[node.name] = Acu(node.name, bus, tuple(j for _, j in sorted(owned[node.name])))
    bitrate = int(db.dbc.attributes["Baudrate"].value)
    ids = {m.frame_id: (j, "setpoint") for j, m in setpoint.items()}
    ids |= {m.frame_id: (j, "feedback") for j, m in feedback.items()}
    return Layout(db, acus, setpoint, feedback, bitrate, ids)
