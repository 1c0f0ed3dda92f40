"""The project's exception types and the exit codes the CLI maps them to.

Exit codes: 0 ok, 1 run failure, 2 invalid input (see :mod:`bevel_taichi.cli`).
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["BevelError", "FolderBusy", "InputError", "RunError", "SpecError", "SpecIssue"]


class BevelError(Exception):
    """Base of every error this package raises on purpose."""

    exit_code = 1


class RunError(BevelError):
    """A run could not complete (backend failure, output not writable, ...)."""

    exit_code = 1


class InputError(BevelError):
    """Bad input that is not a study spec: a missing file, a bad CLI value."""

    exit_code = 2


class FolderBusy(InputError):
    """A results folder another process is writing (its lock is held)."""

    exit_code = 2


@dataclass(frozen=True)
class SpecIssue:
    """One problem in a study spec, located in its YAML source."""

    path: str                 # dotted key path, e.g. "integration.steps_per_period"
    message: str
    file: str = "<dict>"
    line: int | None = None   # 1-based
    column: int | None = None  # 1-based

    def __str__(self) -> str:
        where = self.file if self.line is None else f"{self.file}:{self.line}:{self.column or 1}"
        return f"{where}: {self.path or '<root>'}: {self.message}"


class SpecError(InputError):
    """An invalid study spec; carries every problem found, not just the first."""

    def __init__(self, issues: list[SpecIssue]):
        self.issues = list(issues)
        super().__init__("\n".join(str(i) for i in self.issues))
