"""The evidence of a jump says what the jump is: the amplitude step, from
and to with their sizes, across its bracket, and the classes on both sides;
whatever else joins it (the multipliers' reading, a hysteresis loop's end)
joins it once, in the record and in the report's evidence column."""

from __future__ import annotations

import copy

from bevel_taichi.analysis import bifurcations as bif
from bevel_taichi.measure import _keep_jump_evidence
from bevel_taichi.measure import hysteresis as hy
from bevel_taichi.report.tables import by_line, evidence_text


def bracket(amp_a=0.16, amp_b=0.90, motion_b="P1", inside=()) -> bif.Bracket:
    """A refined jump on the small P1's end: [0.64728, 0.64730], sweep up."""
    a = bif.Point(0.64728, "P1", 0.99, amp_a, 1.0, "single_sided")
    b = bif.Point(0.64730, motion_b, 0.44, amp_b, 1.0, "single_sided")
    return bif.Bracket("jump", "jump", "l", a, b, refined=True, inside=tuple(inside))


def sentences(reading: str) -> list[str]:
    return reading.split("; ")


def test_a_jump_that_stays_p1_reads_as_its_amplitude_step():
    rec = bif.as_record(bracket(), {"xi_p": 0.08})
    ev = rec["evidence"]
    assert (rec["from"], rec["to"]) == ("P1", "P1")
    assert ev["reading"] == ("amplitude step: peak-to-peak x_n 0.16 -> 0.9 (x5.6) across [0.647280, 0.647300], "
                             "both sides P1")
    assert "label change" not in ev["reading"]
    assert (ev["amplitude_from"], ev["amplitude_to"]) == (0.16, 0.90)
    assert (ev["bracket_lo"], ev["bracket_hi"]) == (0.64728, 0.64730)


def test_a_step_down_and_a_step_onto_another_class_say_so():
    down = bif.evidence(bracket(0.90, 0.16))["reading"]
    assert "peak-to-peak x_n 0.9 -> 0.16 (x0.18)" in down
    onto = bif.evidence(bracket(motion_b="UN"))["reading"]
    assert onto.endswith(", P1 -> UN") and "both sides" not in onto


def test_points_inside_the_bracket_follow_the_step_once():
    inside = [bif.Point(0.647285, "UN", 0.9, 0.5, 1.0), bif.Point(0.647290, "P3", 0.8, 0.6, 1.0)]
    reading = bif.evidence(bracket(inside=inside))["reading"]
    parts = sentences(reading)
    assert parts[0].startswith("amplitude step: peak-to-peak x_n 0.16 -> 0.9")
    assert parts[1] == ("between the last point on the left attractor and the first on the right one: "
                        "1 point(s) of another class (P3) and 1 unresolved point(s)")
    assert len(parts) == 2


def test_keeping_the_evidence_beside_the_multipliers_repeats_no_sentence():
    br = bracket(inside=[bif.Point(0.647285, "UN", 0.9, 0.5, 1.0)])
    plain, typed = bif.as_record(br, {}), bif.as_record(br, {})
    typed["evidence"] = {"reading": "leading multiplier 0.99+0j; distance to +1 0.01 (shrinking over 2 points)",
                         "smooth": True, "multipliers_before": [[0.99, 0.0]]}
    records = [plain, typed]
    _keep_jump_evidence([br, br], records)
    # the record's own evidence is the jump's: its sentences once, not twice
    assert plain["evidence"]["reading"] == bif.evidence(br)["reading"]
    parts = sentences(typed["evidence"]["reading"])
    assert parts[:2] == ["leading multiplier 0.99+0j", "distance to +1 0.01 (shrinking over 2 points)"]
    assert parts[2].startswith("amplitude step: ") and len(parts) == len(set(parts)) == 4
    assert typed["evidence"]["smooth"] is True and typed["evidence"]["amplitude_to"] == 0.90
    again = copy.deepcopy(records)
    _keep_jump_evidence([br, br], again)   # once more: nothing added
    assert again == records


def test_an_end_of_a_hysteresis_loop_keeps_the_step_beside_the_loop():
    rec = bif.as_record(bracket(), {})
    loop = {"omega_lo": 0.5707, "omega_hi": 0.6473, "_steps": [[0.645, 0.650]]}
    hy.type_folds([rec], [loop], {})
    hy.type_folds([rec], [loop], {})         # typed twice: the loop's sentence still once
    parts = sentences(rec["evidence"]["reading"])
    assert rec["kind"] == "fold" and rec["evidence"]["hysteresis"] == [0.5707, 0.6473]
    assert parts == [bif.evidence(bracket())["reading"],
                     "an end of the hysteresis loop [0.5707, 0.6473] of the two sweeps"]


def test_join_readings_drops_repeats_and_a_label_change_beside_anything_else():
    assert bif.join_readings("a; b", "b; c", None, "") == "a; b; c"
    assert bif.join_readings("label change", "amplitude step: x") == "amplitude step: x"
    assert bif.join_readings("label change") == "label change"
    assert bif.join_readings(None) == ""


def test_the_report_column_shows_a_repeated_stored_sentence_once():
    """Results written with a sentence twice (or a 'label change' beside
    the step) read right in the report: each sentence once, then the
    smoothness the multipliers showed."""
    step = bif.evidence(bracket())["reading"]
    marks = [{"kind": "jump", "omega": 0.64729, "evidence": {"reading": f"label change; {step}; {step}",
                                                           "smooth": False}},
             {"kind": "grazing", "omega": 0.52}]
    (group,) = by_line(marks, [])
    assert [r["evidence_text"] for r in group["rows"]] == [f"{step} (non-smooth)", "label change"]
    assert evidence_text({"reading": "", "smooth": None}) == "label change"
