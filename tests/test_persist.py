"""The brain file format: round trips, every kind of damage, atomic replacement."""

import os

import pytest

from dav import persist
from dav.persist import BrainFileError


def test_round_trip():
    blob = persist.dumps("Thing", {"a": [1, 2]}, b"\x00payload\xff")
    assert persist.loads(blob, "Thing") == ({"a": [1, 2]}, b"\x00payload\xff")


def test_every_truncation_is_detected():
    blob = persist.dumps("Thing", {"a": 1}, b"0123456789")
    for cut in range(len(blob)):
        with pytest.raises(BrainFileError):
            persist.loads(blob[:cut], "Thing")


def test_every_single_bit_flip_is_detected():
    blob = persist.dumps("Thing", {"a": 1}, b"0123456789")
    for pos in range(len(blob)):
        damaged = bytearray(blob)
        damaged[pos] ^= 0x01
        with pytest.raises(BrainFileError):
            persist.loads(bytes(damaged), "Thing")


def test_wrong_kind_and_newer_version_are_named():
    blob = persist.dumps("Thing", {}, b"")
    with pytest.raises(BrainFileError, match="holds a Thing, not a Other"):
        persist.loads(blob, "Other")
    newer = bytearray(blob)
    newer[8] = 99
    with pytest.raises(BrainFileError, match="format version 99 is newer"):
        persist.loads(bytes(newer), "Thing")


def test_atomic_write_replaces_and_leaves_no_temporary_files(tmp_path):
    target = tmp_path / "b.dav"
    persist.write_atomic(target, b"old")
    persist.write_atomic(target, b"new")
    assert target.read_bytes() == b"new"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["b.dav"]


def test_a_failed_write_keeps_the_old_file(tmp_path, monkeypatch):
    target = tmp_path / "b.dav"
    persist.write_atomic(target, b"old")

    def broken_fsync(fd):
        raise OSError("disk full")

    monkeypatch.setattr(os, "fsync", broken_fsync)
    with pytest.raises(OSError, match="disk full"):
        persist.write_atomic(target, b"new")
    assert target.read_bytes() == b"old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["b.dav"]
