"""tools/screenshot.py, the docs' screenshots: a view of some sections is a
copy of the page that hides the others, and the page itself is untouched."""

from __future__ import annotations

import importlib.util
from pathlib import Path

TOOL = Path(__file__).resolve().parents[2] / "tools" / "screenshot.py"


def _tool():
    spec = importlib.util.spec_from_file_location("screenshot_tool", TOOL)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_a_view_of_some_sections_hides_the_others_in_a_copy(tmp_path):
    tool = _tool()
    folder = tmp_path / "quickstart"
    folder.mkdir()
    page = folder / "report.html"
    html = ('<html><head><title>t</title></head><body><main><header id="summary"></header>'
            '<section id="overview"></section><section id="key"></section></main></body></html>')
    page.write_text(html)
    view = tool.alone(page, ("key",), tmp_path)
    assert page.read_text() == html                                   # the report itself is untouched
    text = view.read_text()
    assert "main > *:not(#key) { display: none !important; }" in text and text.index("<style>") < text.index("</head>")
    assert tool.alone(page, ("bifurcation", "amplitude"), tmp_path).read_text().count(":not(#") == 2
    assert {shot[0] for shot in tool.SHOTS} == {"report.png", "report_seed_baseline.png",
                                               "report_seed_baseline_figures.png", "report_key.png"}
    for name, *_ in tool.SHOTS:                # every screenshot the tool writes is in the docs
        assert (TOOL.parents[1] / "docs" / name).is_file(), name
