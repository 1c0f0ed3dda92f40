"""One results folder's I/O (bevel_taichi.outdir): writes that change
several entries together and roll back, the sweep after an interrupted
one, the foreign-file checks, and the basins write that goes through it."""

from __future__ import annotations

import os

import numpy as np
import pytest
import xarray as xr

from bevel_taichi import outdir, store
from bevel_taichi.attractors import basins
from bevel_taichi.errors import InputError, RunError


def text_writer(content: str):
    def write(path):
        path.write_text(content)
    return write


def folder_writer(content: str):
    def write(path):
        path.mkdir()
        (path / "data").write_text(content)
    return write


def leftovers(out) -> list[str]:
    return sorted(p for p in os.listdir(out) if outdir.is_temporary(p))


@pytest.fixture
def old(tmp_path):
    """A folder holding the old pair: a store folder and a record file."""
    outdir.replace_together(tmp_path, {"a.zarr": folder_writer("old"), "a.json": text_writer("old")})
    return tmp_path


def test_the_entries_are_replaced_together_and_claimed(old):
    outdir.replace_together(old, {"a.zarr": folder_writer("new"), "a.json": text_writer("new")}, by="test")
    assert (old / "a.zarr" / "data").read_text() == "new" and (old / "a.json").read_text() == "new"
    assert outdir.owned(old, by="test") == {"a.zarr", "a.json"}
    assert leftovers(old) == []


def test_a_writer_that_fails_midway_leaves_the_old_entries(old):
    def broken(path):
        raise OSError(28, "No space left on device")

    with pytest.raises(OSError, match="No space"):
        outdir.replace_together(old, {"a.zarr": folder_writer("new"), "a.json": broken})
    assert (old / "a.zarr" / "data").read_text() == "old" and (old / "a.json").read_text() == "old"
    assert leftovers(old) == []


@pytest.mark.parametrize("exception", [OSError(28, "No space left on device"), KeyboardInterrupt()])
def test_a_rename_that_fails_after_the_first_puts_the_old_entries_back(old, monkeypatch, exception):
    real = os.replace

    def replace(src, dst):
        if ".results-" in str(src) and str(dst) == str(old / "a.json"):   # the second new entry
            raise exception
        return real(src, dst)

    monkeypatch.setattr(os, "replace", replace)
    with pytest.raises(type(exception)):
        outdir.replace_together(old, {"a.zarr": folder_writer("new"), "a.json": text_writer("new")})
    monkeypatch.undo()
    assert (old / "a.zarr" / "data").read_text() == "old" and (old / "a.json").read_text() == "old"
    assert leftovers(old) == []


def test_the_sweep_puts_back_what_a_killed_write_had_moved_aside(old):
    aside = old / ".old-killed"
    aside.mkdir()
    os.replace(old / "a.zarr", aside / "a.zarr")        # killed between moving aside and renaming in
    (old / ".results-killed").mkdir()
    assert outdir.sweep(old) == [".old-killed", ".results-killed"]
    assert (old / "a.zarr" / "data").read_text() == "old"
    assert leftovers(old) == []


def test_refuse_foreign_names_the_files_the_tool_did_not_write(tmp_path):
    outdir.claim(tmp_path, "mine.json")
    (tmp_path / "mine.json").write_text("{}")
    (tmp_path / "theirs.json").write_text("{}")
    assert outdir.not_ours(tmp_path, ["mine.json", "theirs.json", "absent.json"]) == ["theirs.json"]
    outdir.refuse_foreign(tmp_path, ["mine.json", "absent.json"])
    with pytest.raises(InputError, match="theirs.json already exists and bevel-taichi did not write"):
        outdir.refuse_foreign(tmp_path, ["mine.json", "theirs.json"])


def tiny_basins(value: float) -> xr.Dataset:
    return xr.Dataset({"attractor": (("vth", "th"), np.full((2, 3), value))})


def test_a_failed_basins_write_keeps_the_previous_basins(tmp_path, monkeypatch):
    basins.write(tmp_path, tiny_basins(1.0))
    real = os.replace

    def replace(src, dst):
        if str(dst) == str(tmp_path / basins.BASINS) and ".results-" in str(src):
            raise OSError(28, "No space left on device")
        return real(src, dst)

    monkeypatch.setattr(os, "replace", replace)
    with pytest.raises(RunError, match="No space left on device"):
        basins.write(tmp_path, tiny_basins(2.0))
    monkeypatch.undo()
    with xr.open_zarr(tmp_path / basins.BASINS) as back:
        assert float(back["attractor"].max()) == 1.0
    assert basins.BASINS in outdir.owned(tmp_path, by="basins")
    assert leftovers(tmp_path) == []
    basins.write(tmp_path, tiny_basins(2.0))
    with xr.open_zarr(tmp_path / basins.BASINS) as back:
        assert float(back["attractor"].max()) == 2.0


def test_results_and_summary_change_together(tmp_path, monkeypatch):
    store.write(tmp_path, tiny_basins(1.0), {"spec_hash": "first"})
    real = os.replace

    def replace(src, dst):
        if str(dst) == str(tmp_path / store.SUMMARY) and ".results-" in str(src):
            raise OSError(5, "Input/output error")
        return real(src, dst)

    monkeypatch.setattr(os, "replace", replace)
    with pytest.raises(RunError):
        store.write(tmp_path, tiny_basins(2.0), {"spec_hash": "second"})
    monkeypatch.undo()
    ds, summary = store.read(tmp_path)
    assert summary["spec_hash"] == "first" and float(ds["attractor"].max()) == 1.0
