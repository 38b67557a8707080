"""The joint-group driver: a device of the device server made of ACUs, reached through the
CANPC gateway over UDP (thesis Fig. 2.21: the server's device threads talk to the ACUs only
through CANPC). Setpoints and feedback are encoded and decoded with the DBC by cantools.
"""

from __future__ import annotations

import socket
import time

import numpy as np

from dav.server.can.layout import POSITION, VELOCITY, layout
from dav.server.devices import Device
from dav.server.protocol import (
    MAX_FRAMES,
    CanFrame,
    Header,
    ProtocolError,
    Type,
    now_ns,
    pack,
    pack_frames,
    unpack,
    unpack_frames,
)


class JointGroup(Device):
    """The joints of ``acus``; data is 3 x n: positions (rad), velocities (rad/s) and
    armature currents (A); a command is n setpoints: positions, or velocities for the wheels'
    rolling joints. ``gateway`` is the CANPC's (host, port)."""

    driver = "joints"

    def __init__(
        self,
        name: str,
        *,
        acus: list[str],
        gateway: tuple[str, int],
        rate: float = 100.0,
        secret: bytes | None = None,
        **options,
    ):
        super().__init__(name, rate=rate, **options)
        self.layout = layout()
        chosen = [self.layout.acu(a) for a in acus]
        self.joints = [j for a in chosen for j in a.joints]
        if len(self.joints) > MAX_FRAMES:
            raise ValueError(f"device {name!r}: {len(self.joints)} joints exceed a datagram")
        self.bus = {j: a.bus for a in chosen for j in a.joints}
        self.listen = sum(1 << b for b in {a.bus for a in chosen})
        self.column = {self.layout.feedback[j].frame_id: k for k, j in enumerate(self.joints)}
        self.velocity_mode = np.array([j.startswith("base_roll") for j in self.joints])
        n = len(self.joints)
        self.fields = f"3 x {n}: position (rad), velocity (rad/s), current (A) of "
        self.fields += ",".join(self.joints)
        self.command_fields, self.command_shape = f"{n} setpoints (rad; rad/s for wheels)", (n,)
        self.state = np.zeros((3, n))
        self.fed = 0  # feedback frames decoded
        self.secret = secret
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.connect(tuple(gateway))
        self.sock.setblocking(False)
        self.seq, self._registered = 0, 0.0

    def act(self, command: np.ndarray) -> None:
        frames = []
        for j, value, wheel in zip(self.joints, command, self.velocity_mode, strict=True):
            m = self.layout.setpoint[j]
            signals = {"Position": 0.0 if wheel else value, "Velocity": value if wheel else 0.0,
                       "Mode": VELOCITY if wheel else POSITION}  # fmt: skip
            frames.append(CanFrame(self.bus[j], m.frame_id, m.encode(signals)))
        self._send(frames)

    def check(self, command: np.ndarray) -> np.ndarray:
        command = super().check(command)
        if (np.abs(command) > 2147).any():
            raise ProtocolError(f"device {self.name!r}: setpoints beyond +-2147")
        return command

    def sample(self):
        if time.monotonic() - self._registered > 1.0:  # (re)join the gateway's listeners
            self._send([])
        while True:
            try:
                datagram = self.sock.recv(65535)
            except (BlockingIOError, ConnectionRefusedError):
                break
            try:
                header, payload = unpack(datagram, self.secret)
                _, frames = unpack_frames(payload)
            except ProtocolError:
                continue
            for f in frames:
                k = self.column.get(f.id)
                if k is not None:
                    v = self.layout.feedback[self.joints[k]].decode(f.data)
                    self.state[:, k] = v["Position"], v["Velocity"], v["Current"]
                    self.fed += 1
        return self.state.copy(), time.time()

    def _send(self, frames: list[CanFrame]) -> None:
        self.seq += 1
        payload = pack_frames(frames, listen=self.listen)
        try:
            self.sock.send(pack(Header(Type.CAN, 0, self.seq, now_ns()), payload, self.secret))
        except OSError:
            return
        self._registered = time.monotonic()
