"""The tool deletes or replaces only what it can prove it wrote, leaves no
temporary files behind, and says truthfully what an interrupt kept.

The CLI is called in-process through :func:`bevel_taichi.cli.main` on tiny
studies (a few trajectories, a few periods)."""

from __future__ import annotations

import contextlib
import io
import json
import os
import shutil
import textwrap
from pathlib import Path

import pytest
import xarray as xr

from bevel_taichi import executors, outdir, store
from bevel_taichi.cli import main
from bevel_taichi.errors import InputError, RunError
from bevel_taichi.spec import load_study

TINY = """\
name: tiny_safety
model: {xi_p: 0.08, b: 1.0, b_j: 1.0}
sweep:
  omega: [0.5, 0.7, 0.9, 1.1, 1.3, 1.7]
integration: {method: rk4, steps_per_period: 32, transient_periods: 4, record_periods: 4}
analysis: {refine: false}
record: [x_n]
"""


def write_spec(folder: Path, text: str = TINY, name: str = "study.yaml") -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    (folder / name).write_text(textwrap.dedent(text))
    return folder / name


def run_cli(capsys, *argv) -> tuple[int, str, str]:
    rc = main([str(a) for a in argv])
    captured = capsys.readouterr()
    return rc, captured.out, captured.err


def snapshot(folder: Path) -> dict[str, bytes]:
    """Every file under ``folder`` (relative path -> bytes)."""
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


def temporaries(folder: Path) -> list[str]:
    return [str(p.relative_to(folder)) for p in folder.rglob("*") if outdir.is_temporary(p.name)]


@pytest.fixture
def tiny(tmp_path) -> Path:
    return write_spec(tmp_path / "specs")


@pytest.fixture(scope="module")
def completed(tmp_path_factory) -> tuple[Path, str]:
    """One finished ``run`` of TINY (results, summary, report, the marker)
    and its stdout, for the tests that start from a finished folder: each
    copies it (:func:`finished`) and never writes here."""
    folder = tmp_path_factory.mktemp("completed")
    out, stdout, stderr = folder / "out", io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(stdout), contextlib.redirect_stderr(stderr):
        rc = main(["run", str(write_spec(folder / "specs")), "-o", str(out), "--quiet"])
    assert rc == 0, stderr.getvalue()
    return out, stdout.getvalue()


def finished(completed, tmp_path) -> Path:
    """TMP_PATH/out: a copy of the finished run of TINY (the same folder a
    ``run tiny -o out`` leaves)."""
    out = tmp_path / "out"
    shutil.copytree(completed[0], out)
    return out


# --- nothing of the user's is touched ----------------------------------------------

def _users_folder(out: Path) -> None:
    (out / "figures").mkdir(parents=True)
    (out / "figures" / "my_plot.png").write_bytes(b"user's plot")
    (out / "results.zarr").mkdir()
    (out / "results.zarr" / "keep.txt").write_text("keep me\n")
    (out / "report.html").write_text("<p>mine</p>\n")
    (out / "summary.json").write_text('{"mine": true}\n')


def _foreign_zarr(out: Path) -> None:
    (out / "results.zarr").mkdir(parents=True)
    (out / "results.zarr" / "keep.txt").write_text("keep me\n")


@pytest.mark.parametrize("fill, named", [(_users_folder, "figures, report.html, results.zarr, summary.json"),
                                         (_foreign_zarr, "results.zarr")],
                         ids=["users-files", "foreign-zarr"])
def test_directory_of_someone_elses_files_is_refused_untouched(capsys, tiny, tmp_path, fill, named):
    out = tmp_path / "out"
    fill(out)
    before = snapshot(out)
    rc, _, err = run_cli(capsys, "run", tiny, "-o", out, "--quiet")
    assert rc == 2, err
    assert named in err and "another -o" in err and "Traceback" not in err
    assert snapshot(out) == before
    assert sorted(os.listdir(out)) == sorted({p.split("/")[0] for p in before})


@pytest.mark.slow
def test_foreign_figure_next_to_real_results_is_refused(capsys, tiny, tmp_path, completed):
    out = finished(completed, tmp_path)
    (out / "figures" / "my_plot.png").write_bytes(b"user's plot")
    before = snapshot(out)
    rc, _, err = run_cli(capsys, "run", tiny, "-o", out, "--quiet")
    assert rc == 2 and "figures/my_plot.png" in err and "Traceback" not in err
    assert snapshot(out) == before


@pytest.mark.slow
def test_users_figure_survives_a_rerender(capsys, tmp_path, completed):
    out = finished(completed, tmp_path)
    (out / "figures" / "my_plot.png").write_bytes(b"user's plot")
    (out / "figures" / "stale.png").write_bytes(b"an earlier report's figure")
    outdir.claim(out, "figures/stale.png", by="report")
    rc, _, err = run_cli(capsys, "report", out)
    assert rc == 0, err
    assert (out / "figures" / "my_plot.png").read_bytes() == b"user's plot"
    assert not (out / "figures" / "stale.png").exists()           # the tool's own, no longer drawn
    assert "figures/stale.png" not in outdir.owned(out)
    assert {f"figures/{p.name}" for p in (out / "figures").glob("*.png")} - outdir.owned(out) \
        == {"figures/my_plot.png"}


@pytest.mark.slow
def test_report_refuses_to_replace_a_report_it_did_not_write(capsys, tiny, tmp_path):
    out = tmp_path / "out"
    assert run_cli(capsys, "run", tiny, "-o", out, "--quiet", "--no-report")[0] == 0
    (out / "report.html").write_text("<p>mine</p>\n")
    rc, _, err = run_cli(capsys, "report", out)
    assert rc == 2 and "report.html" in err
    assert (out / "report.html").read_text() == "<p>mine</p>\n"


def test_output_path_is_a_file(capsys, tiny, tmp_path):
    target = tmp_path / "a_file"
    target.write_text("data\n")
    rc, _, err = run_cli(capsys, "run", tiny, "-o", target, "--quiet")
    assert rc == 2 and str(target) in err and "file" in err and "Traceback" not in err
    assert target.read_text() == "data\n"


# --- interrupts and leftovers ----------------------------------------------------------

def _interrupt_after(monkeypatch, n_chunks: int) -> None:
    real_write = store.ChunkStore.write_chunk
    written = []

    def write_chunk(self, cid, arrays, meta):
        if len(written) == n_chunks:
            raise KeyboardInterrupt
        written.append(cid)
        real_write(self, cid, arrays, meta)

    monkeypatch.setattr(store.ChunkStore, "write_chunk", write_chunk)


@pytest.mark.slow
def test_interrupt_in_the_chunk_loop_names_path_and_count(capsys, tiny, tmp_path, monkeypatch):
    out = tmp_path / "out"
    _interrupt_after(monkeypatch, 1)
    rc, _, err = run_cli(capsys, "run", tiny, "-o", out, "--quiet", "--chunk", "2")
    assert rc == 130
    assert len(store.ChunkStore(out).manifest()["chunks"]) == 3
    assert f"1 of 3 chunks kept in {out / store.WORK}" in err and "OUT" not in err
    monkeypatch.undo()
    rc, _, err = run_cli(capsys, "run", tiny, "-o", out, "--quiet", "--chunk", "2")
    assert rc == 0, err
    assert not (out / store.WORK).exists() and temporaries(out) == []


def test_interrupt_before_any_chunk_says_none_finished(capsys, tiny, tmp_path, monkeypatch):
    out = tmp_path / "out"
    _interrupt_after(monkeypatch, 0)
    rc, _, err = run_cli(capsys, "run", tiny, "-o", out, "--quiet")
    assert rc == 130 and "before any chunk had finished" in err and "chunks kept" not in err
    assert not (out / store.WORK).exists()


@pytest.mark.slow
def test_interrupt_during_the_final_write_leaves_no_temporaries(capsys, tiny, tmp_path, monkeypatch):
    out = tmp_path / "out"

    def interrupted_to_zarr(self, *args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(xr.Dataset, "to_zarr", interrupted_to_zarr)
    rc, _, err = run_cli(capsys, "run", tiny, "-o", out, "--quiet")
    assert rc == 130 and "chunks kept in" in err
    monkeypatch.undo()
    assert temporaries(out) == [] and not (out / store.RESULTS).exists()
    # what a harder kill leaves behind is swept by the next run of the same directory
    (out / ".results-x1y2").mkdir()
    (out / ".results-x1y2" / "summary.json").write_text("{}")
    (out / ".report.html.tmp").write_text("half")
    rc, _, err = run_cli(capsys, "run", tiny, "-o", out, "--quiet")
    assert rc == 0, err
    assert temporaries(out) == [] and not (out / store.WORK).exists()


@pytest.mark.parametrize("error, code", [(RunError, 1), (InputError, 2)])
def test_failed_dask_start_leaves_no_work(capsys, tiny, tmp_path, monkeypatch, error, code):
    def failing(*args, **kwargs):
        raise error("cannot reach the Dask scheduler tcp://127.0.0.1:9")

    monkeypatch.setattr(executors, "DaskExecutor", failing)
    out = tmp_path / "out"
    rc, _, err = run_cli(capsys, "run", tiny, "-o", out, "--quiet", "--executor", "dask",
                         "--scheduler", "tcp://127.0.0.1:9")
    assert rc == code and "Dask scheduler" in err
    assert not (out / store.WORK).exists()


# --- the tool's own directory -----------------------------------------------------------

@pytest.mark.slow
def test_edited_study_replaces_its_results_and_keep_previous_keeps_them(capsys, tiny, tmp_path, completed):
    out = finished(completed, tmp_path)
    old, old_summary = load_study(tiny).hash, (out / store.SUMMARY).read_bytes()
    edited = write_spec(tmp_path / "specs", TINY.replace("xi_p: 0.08", "xi_p: 0.09"), "edited.yaml")
    new = load_study(edited).hash
    rc, _, err = run_cli(capsys, "run", edited, "-o", out, "--quiet", "--keep-previous")
    assert rc == 0, err
    assert old[:12] in err and new[:12] in err and len(err.strip().splitlines()) == 1
    previous = tmp_path / f"out.previous-{old[:12]}"
    assert (previous / store.SUMMARY).read_bytes() == old_summary
    assert store.read(previous)[1]["spec_hash"] == old and (previous / "report.html").is_file()
    assert json.loads((previous / outdir.MARKER).read_text())["spec_hash"] == old
    assert store.read(out)[1]["spec_hash"] == new
    # back to the first spec without --keep-previous: replaced in place, one line naming both
    rc, _, err = run_cli(capsys, "run", tiny, "-o", out, "--quiet")
    assert rc == 0 and new[:12] in err and old[:12] in err
    assert store.read(out)[1]["spec_hash"] == old
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out", previous.name, "specs"]


@pytest.mark.slow
def test_replaced_results_without_a_report_leave_no_stale_report(capsys, tiny, tmp_path, completed):
    out = finished(completed, tmp_path)
    edited = write_spec(tmp_path / "specs", TINY.replace("xi_p: 0.08", "xi_p: 0.09"), "edited.yaml")
    rc, _, err = run_cli(capsys, "run", edited, "-o", out, "--quiet", "--no-report")
    assert rc == 0, err
    assert not (out / "report.html").exists() and list((out / "figures").glob("*.png")) == []
    points = {p["data"] for p in json.loads((out / "summary.json").read_text())["points"]}
    assert outdir.owned(out) == {store.RESULTS, store.SUMMARY} | points   # the new run's own points only


def test_scheduler_without_dask_is_refused(capsys, tiny, tmp_path):
    rc, _, err = run_cli(capsys, "run", tiny, "-o", tmp_path / "out", "--quiet",
                         "--scheduler", "tcp://127.0.0.1:9")
    assert rc == 2 and "--executor dask" in err
    assert not (tmp_path / "out").exists()


@pytest.mark.slow
def test_resume_over_complete_results_says_nothing_was_run(capsys, tiny, tmp_path, completed):
    out = finished(completed, tmp_path)
    assert "nothing was run" not in completed[1]
    before = snapshot(out)
    rc, stdout, err = run_cli(capsys, "run", tiny, "-o", out, "--quiet", "--resume")
    assert rc == 0, err
    assert "nothing was run" in stdout and "already" in stdout
    assert snapshot(out) == before


@pytest.mark.slow
def test_a_points_figure_survives_a_rerender_of_the_report(capsys, tiny, tmp_path, completed):
    out = finished(completed, tmp_path)
    rc, _, err = run_cli(capsys, "point", tiny, "--omega", "0.9", "-o", out)
    assert rc == 0, err
    figure = next(rel for rel in outdir.owned(out, by="point") if rel.startswith("figures/"))
    before = (out / figure).read_bytes()
    assert run_cli(capsys, "report", out)[0] == 0
    assert (out / figure).read_bytes() == before and figure in outdir.owned(out)
    assert run_cli(capsys, "run", tiny, "-o", out, "--quiet")[0] == 0   # the point's files are the tool's
