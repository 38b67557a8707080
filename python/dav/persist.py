"""Versioned, checksummed, atomically written files for learned state ("brains").

Layout, all integers little-endian::

    b"DAVFILE\\0"  magic (8 bytes)
    u16            format version
    u16            length of the kind name, then the kind name (ASCII, e.g. "IHDRRegressor")
    u32            length of the JSON metadata, then the metadata (UTF-8)
    u64            length of the payload, then the payload (opaque bytes)
    32 bytes       SHA-256 of everything before it

A file is written to a temporary name in the same folder, flushed, fsynced and renamed over
the target, so a crash leaves either the old file or the new one, never half of one.
"""

from __future__ import annotations

import hashlib
import json
import os
import struct
import tempfile
from pathlib import Path
from typing import Any

MAGIC = b"DAVFILE\0"
FORMAT_VERSION = 1
_DIGEST = 32


class BrainFileError(ValueError):
    """A file that is not a readable Dav file of the expected kind."""


def dumps(kind: str, meta: dict[str, Any], payload: bytes) -> bytes:
    """Encodes one record in the layout of the module docstring."""
    name = kind.encode("ascii")
    meta_bytes = json.dumps(meta, sort_keys=True).encode("utf-8")
    body = b"".join(
        [
            MAGIC,
            struct.pack("<HH", FORMAT_VERSION, len(name)),
            name,
            struct.pack("<I", len(meta_bytes)),
            meta_bytes,
            struct.pack("<Q", len(payload)),
            payload,
        ]
    )
    return body + hashlib.sha256(body).digest()


def loads(data: bytes, kind: str, source: str = "<bytes>") -> tuple[dict[str, Any], bytes]:
    """Decodes a record, checking magic, version, length, checksum and kind."""

    def fail(problem: str) -> BrainFileError:
        return BrainFileError(f"{source}: {problem}")

    if len(data) < len(MAGIC) or data[: len(MAGIC)] != MAGIC:
        raise fail("not a Dav file (its first bytes are not the Dav magic number)")
    pos = len(MAGIC)

    def take(n: int, what: str) -> bytes:
        nonlocal pos
        if pos + n > len(data):
            raise fail(
                f"file is truncated: {what} needs {n} bytes at offset {pos}, "
                f"the file has {len(data)} bytes"
            )
        chunk = data[pos : pos + n]
        pos += n
        return chunk

    version, name_len = struct.unpack("<HH", take(4, "the header"))
    if version > FORMAT_VERSION:
        raise fail(f"format version {version} is newer than this Dav reads ({FORMAT_VERSION})")
    found = take(name_len, "the kind name").decode("ascii", errors="replace")
    (meta_len,) = struct.unpack("<I", take(4, "the metadata length"))
    meta_bytes = take(meta_len, "the metadata")
    (payload_len,) = struct.unpack("<Q", take(8, "the payload length"))
    payload = take(payload_len, "the payload")
    digest = take(_DIGEST, "the checksum")
    if pos != len(data):
        raise fail(f"{len(data) - pos} unexpected bytes after the checksum")
    if hashlib.sha256(data[: pos - _DIGEST]).digest() != digest:
        raise fail("file is corrupt: its SHA-256 checksum does not match its contents")
    if found != kind:
        raise fail(f"holds a {found}, not a {kind}")
    return json.loads(meta_bytes.decode("utf-8")), payload


def write_atomic(path: str | os.PathLike[str], data: bytes) -> Path:
    """Writes ``data`` to ``path`` through a fsynced temporary file and an atomic rename."""
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent)
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, target)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    dir_fd = os.open(target.parent, os.O_RDONLY)
    try:
        os.fsync(dir_fd)
    finally:
        os.close(dir_fd)
    return target


def save(path: str | os.PathLike[str], kind: str, meta: dict[str, Any], payload: bytes) -> Path:
    return write_atomic(path, dumps(kind, meta, payload))


def load(path: str | os.PathLike[str], kind: str) -> tuple[dict[str, Any], bytes]:
    source = os.fspath(path)
    try:
        data = Path(path).read_bytes()
    except FileNotFoundError:
        raise BrainFileError(f"{source}: no such file") from None
    return loads(data, kind, source)
