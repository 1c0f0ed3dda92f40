"""docs/article.md and the generated blocks of README.md and the studies'
headers (bevel_taichi.article): the rules that compare and replace them,
and, slow, that the committed text is what ``bevel-taichi article`` writes
from fresh runs of the shipped studies."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from bevel_taichi import article as art
from bevel_taichi.workflows.article_page import measure
from bevel_taichi.cli import main

ROOT = Path(__file__).resolve().parents[1]


def test_numbers_agree_within_rounding_and_words_exactly():
    assert art.agree("jump at 0.6473, 34 of 51 CH, lle 0.068, met", "jump at 0.6475, 35 of 51 CH, lle 0.070, met")
    assert not art.agree("jump at 0.6473", "jump at 0.6493")             # 20 refinement tolerances
    assert art.agree("| 1.7216 | 1.308 |", "| 1.7213 (+-0.0001, through unresolved points) | 1.308 |")
    assert not art.agree("jump at 0.6473", "jump at 0.6573")             # a located point moved
    assert not art.agree("34 of 51 CH", "24 of 51 CH")                   # a count changed
    assert not art.agree("| met |", "| **not met** |")                   # a verdict changed
    assert not art.agree("P1 -> P2 0.8758", "P1 -> P4 0.8758")           # a period is a word, not a number
    assert not art.agree("a, 0.5", "a, 0.5, 0.6")


def test_a_block_is_replaced_between_its_markers_only():
    text = f"head\n# {art.BEGIN}\n# old\n# {art.END}\nname: x\n"
    assert art._replace(text, ["new 1", "new 2"], "# ", "s.yaml") == \
        f"head\n# {art.BEGIN}\n# new 1\n# new 2\n# {art.END}\nname: x\n"
    page = f"a\n<!-- {art.BEGIN} -->\nold\n<!-- {art.END} -->\nb"
    assert art._replace(page, ["new"], "", "R.md") == f"a\n<!-- {art.BEGIN} -->\nnew\n<!-- {art.END} -->\nb"


def test_a_checkout_without_the_studies_or_markers_is_invalid_input(tmp_path, capsys):
    assert main(["article", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "seed_baseline.yaml" in err and "Traceback" not in err
    with pytest.raises(art.InputError, match="no generated block"):
        art._replace("name: x\n", ["y"], "# ", "studies/x.yaml")


def test_every_generated_file_has_its_markers():
    for rel in [art.PAGE, art.README] + [f"studies/{n}.yaml" for n in art.HEADERS]:
        text = (ROOT / rel).read_text()
        assert art.BEGIN in text and art.END in text, rel


@pytest.mark.slow
def test_the_committed_page_and_blocks_are_what_the_command_writes(tmp_path):
    """Runs the four studies (about 30-60 s on 2 cores) and compares."""
    root = tmp_path / "checkout"
    (root / "docs").mkdir(parents=True)
    shutil.copytree(ROOT / "studies", root / "studies")
    for rel in (art.PAGE, art.README):
        shutil.copy(ROOT / rel, root / rel)
    files = art.generate(root, measure(root, tmp_path / "runs"))
    assert art.stale(ROOT, files) == [], "run `bevel-taichi article` and commit what it writes"
    page = files[art.PAGE]
    for claim in ("grazing", "jump", "period doubling P1 -> P2", "chaos onset", "back to period 1",
                  "jump unaffected, xi_p = 0.10", "chaos suppressed in [1.35, 1.6], xi_p = 0.12",
                  "amplitudes lower by up to 30 %", "Lyapunov exponent"):
        assert claim in page


def test_a_header_rewrapped_around_a_note_still_agrees():
    old = "# last return to P1 1.7216, peak x_n\n# peak-to-peak 1.308; xi_p = 0.10\n"
    new = ("# last return to P1 1.7213 (+-0.0001, through\n# unresolved points), peak x_n peak-to-peak"
           " 1.308;\n# xi_p = 0.10\n")
    assert art.agree(old, new)
    assert not art.agree(old, new.replace("1.308", "1.708"))       # an amplitude 30 % larger
    assert not art.agree(old, new.replace("1.7213", "1.7313"))     # a located point moved
