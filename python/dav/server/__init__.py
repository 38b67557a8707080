"""The distributed control system of thesis 2.6: a UDP device server with a daemon thread per
device and latest-value buffers, its clients, and the CAN side (gateway and ACUs)."""

from dav.server.client import Client, DeviceInfo, Record, ServerError
from dav.server.protocol import Mode

__all__ = ["Client", "DeviceInfo", "Mode", "Record", "ServerError"]
