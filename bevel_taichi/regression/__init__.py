"""Regression checks of located bifurcation points (``bevel-taichi check``).

A run's summary.json lists the bifurcation points it located (kind, omega,
the values of the other axes of its omega line, direction, ...; see
:mod:`bevel_taichi.analysis.bifurcations`). A check compares them with
expected points, which come from a study's ``expect:`` block
(:class:`~bevel_taichi.spec.ExpectSpec`) or from a reference file.

Matching (:func:`compare`, pure): a measured point can stand for an expected
one when it has the same kind, lies on the same line (every line key of the
expected point equal to the measured entry's value, numbers within
:data:`LINE_ATOL`) and is within the capture distance, :data:`CAPTURE`
times the point's tolerance, of its omega. Pairing is one to one, nearest
pairs first: a measured point serves at most one expected point. A paired
expected point is ``ok`` when |difference| <= tolerance and ``moved`` when
outside; an unpaired one is ``missing``. Measured points of a checked kind
(``kinds``, default: the kinds of the expected points) that serve no
expected point are ``unexpected``. Every status but ``ok`` fails the check.

:func:`bevel_taichi.workflows.checks.check` runs the whole check: it
measures the study into its results directory (a cache it replaces when it
holds another spec's results), or reuses a results directory of the same
spec, compares, and writes ``OUT/check.json`` (:func:`check_record`), the
JUnit file, the rewritten reference (``--update``) and the report. This
package compares and records; it runs nothing.

Reference file (JSON), written by ``bevel-taichi check --update``::

    {
      "study": "ci_check",                  # informational
      "spec_hash": "3f2a...",               # hash of the spec that measured it (informational)
      "tolerance": 0.001,                   # default per-point tolerance in omega
      "kinds": ["grazing", "jump"],         # optional: kinds whose unexpected points fail
      "points": [
        {"kind": "grazing", "omega": 0.53209},
        {"kind": "jump", "omega": 1.2345, "xi_p": 1.0, "direction": "down", "tolerance": 0.002}
      ]
    }

``points`` entries are those of an ``expect:`` block: kind, omega, optional
tolerance and direction, the other axes' values as extra keys, and
``source``: ``sweep`` (default) or ``continuation``. Continuation points
(kinds fold, period_doubling, neimark_sacker, grazing, branch_point) are
compared, by the same rules, with the special points of ``bevel-taichi
continue``, which the check runs into the results directory when there are
any (:func:`bevel_taichi.workflows.checks.continuation_rows`); their rows carry ``source`` in
check.json and ``--update`` keeps them as they were.
``--update`` rewrites the points of the checked kinds from the measured ones
and keeps the points of every other kind as they were.

Modules: :mod:`.compare` (pairing, pure), :mod:`.reference` (reference
files), :mod:`.output` (text table, JUnit), :mod:`.check` (expected points, check.json, JUnit, the
updated reference).
"""

from .check import (CHECK_RECORD, check_lines, check_record, expected_points, stored_summary, update_reference,
                    write_junit)
from .compare import (CAPTURE, LINE_ATOL, Expected, Row, compare, exit_code, expectations, line_keys,
                      nearest, on_line, pairs, summary_rows)
from .output import junit, line_label, table
from .reference import read_reference, reference_points, write_reference

__all__ = ["CAPTURE", "CHECK_RECORD", "LINE_ATOL", "Expected", "Row", "check_lines", "check_record", "compare",
           "exit_code", "expectations", "expected_points", "junit", "line_keys", "line_label", "nearest", "on_line",
           "pairs", "read_reference", "reference_points", "stored_summary", "summary_rows", "table",
           "update_reference", "write_junit", "write_reference"]
