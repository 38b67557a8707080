"""What every server of the project asks of an address: is it this machine only? A server
bound beyond loopback must ask for a token or a shared secret."""

from __future__ import annotations

import ipaddress

LOOPBACK_NAMES = frozenset({"localhost", "127.0.0.1", "::1"})


def is_loopback(host: str) -> bool:
    """Whether ``host`` (a name or an address) is this machine only; no name is looked up,
    so a name that some resolver maps to 127.0.0.1 does not count."""
    if host in LOOPBACK_NAMES:
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False
