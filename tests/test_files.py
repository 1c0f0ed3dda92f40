"""Atomic file writes (bevel_taichi.files)."""

from __future__ import annotations

import os

import pytest

from bevel_taichi.files import write_atomic


def test_writes_text_and_bytes_and_replaces(tmp_path):
    target = tmp_path / "a.json"
    write_atomic(target, "first")
    write_atomic(target, b"\x00second")
    assert target.read_bytes() == b"\x00second"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.json"]
    assert target.stat().st_mode & 0o444 == 0o444


def test_a_failed_rename_keeps_the_old_file_and_leaves_nothing(tmp_path, monkeypatch):
    target = tmp_path / "a.json"
    target.write_text("old")

    def broken(src, dst):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "replace", broken)
    with pytest.raises(OSError):
        write_atomic(target, "new")
    assert target.read_text() == "old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.json"]
