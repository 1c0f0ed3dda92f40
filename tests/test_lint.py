"""The code passes the linter configured in pyproject.toml ([tool.ruff]).

ruff is part of the ``test`` extra, so every machine that installs the
tests has it; the check runs as ``python -m ruff`` from the interpreter
running the tests, so it is the pinned ruff of this environment, not
whichever one is first on PATH. A missing ruff fails the test rather than
skipping it: a skipped lint check would let unlinted code pass CI."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def test_ruff_check_passes():
    done = subprocess.run([sys.executable, "-m", "ruff", "check", "--no-cache", "."], cwd=REPO,
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stdout + done.stderr


def test_the_pre_commit_hook_runs_the_same_check():
    import yaml

    config = yaml.safe_load((REPO / ".pre-commit-config.yaml").read_text(encoding="utf-8"))
    hooks = [hook for repo in config["repos"] for hook in repo["hooks"]]
    entries = [hook["entry"].split() for hook in hooks if hook["id"] == "ruff"]
    assert len(entries) == 1 and entries[0][entries[0].index("ruff") + 1] == "check", entries
    # a hook that rewrote files would pass a commit the suite then fails
    assert "--fix" not in entries[0]
