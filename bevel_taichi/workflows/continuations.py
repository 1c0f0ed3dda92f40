"""The periodic branches of a study over a parameter range (``bevel-taichi
continue``): :func:`bevel_taichi.continuation.run.continue_study` into the
results folder, then the report re-rendered with the branches."""

from __future__ import annotations

from ..continuation.run import continue_study as follow_branches

__all__ = ["continue_study", "render_report"]


def render_report(out) -> tuple[str | None, str | None]:
    """Re-render OUT's report with the continuation: (its path, None) or
    (None, the error's message); the continuation files stay either way."""
    from ..errors import BevelError
    from ..report import render_report   # matplotlib and jinja2 load only when a report is made

    try:
        return str(render_report(out)), None
    except BevelError as exc:
        return None, str(exc)


def continue_study(study, out=None, parameter: str | None = None, *, report: bool = True,
                   two_parameter: str | None = None) -> dict:
    """:func:`bevel_taichi.continuation.run.continue_study`, and with ``out``
    the report re-rendered there unless ``report`` is false (its path under
    ``"report"``, or its error under ``"report_error"``, in the returned
    record). The report is rendered inside the continuation's lock. With
    ``two_parameter`` the folds and doublings are then continued in (omega,
    that parameter) (:mod:`bevel_taichi.continuation.curves`)."""
    return follow_branches(study, out, parameter, render=render_report if report and out is not None else None,
                           two_parameter=two_parameter)
