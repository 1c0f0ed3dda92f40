"""``bevel-taichi report`` on a folder that holds only basins.zarr (what
``bevel-taichi basins`` writes): its page, with the basin figure and the
attractors with their basin fractions. The basins are synthetic: the page
only reads them."""

from __future__ import annotations

import json
from html.parser import HTMLParser

import numpy as np
import xarray as xr

from bevel_taichi import outdir, store
from bevel_taichi.cli import main

ATTRACTORS = [
    {"motion": "P1", "fraction": 0.625, "lle": -0.02, "x_n_min": 0.4, "x_n_max": 1.3, "impact": "single_sided",
     "rare": False, "family": False, "spread": None, "merged_from": 1},
    {"motion": "P2", "fraction": 0.3125, "lle": -0.01, "x_n_min": -1.2, "x_n_max": 1.6, "impact": "double_sided",
     "rare": False, "family": True, "spread": {"x_n_min": [-1.3, -1.1], "x_n_max": [1.5, 1.7]}, "merged_from": 2},
]


def basins_folder(out):
    out.mkdir()
    th, vth = np.linspace(-1, 1, 8), np.linspace(-0.5, 0.5, 6)
    label = np.where(np.add.outer(vth, th) > 0.3, 1, 0)
    label[0, 0] = -1
    ds = xr.Dataset({"attractor": (("vth", "th"), label),
                     "motion": (("vth", "th"), np.where(label == 1, "P2", "P1"))},
                    coords={"th": th, "vth": vth})
    ds.attrs.update({"study": "bistable", "spec_hash": "x", "plane": json.dumps(["th", "vth"]),
                     "at": json.dumps({"omega": 1.75, "xi_p": 0.08, "b": 1.0}),
                     "attractors": json.dumps(ATTRACTORS), "failed_fraction": 1 / 48,
                     "transient_periods": 400, "record_periods": 64})
    ds.to_zarr(out / "basins.zarr", mode="w", consolidated=True, zarr_format=store.ZARR_FORMAT)
    outdir.claim(out, "basins.zarr")
    return out


class Page(HTMLParser):
    def __init__(self, html):
        super().__init__()
        self.ids, self.srcs, self.text = set(), [], []
        self.feed(html)

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        if "id" in attrs:
            self.ids.add(attrs["id"])
        if tag == "img":
            self.srcs.append(attrs.get("src", ""))

    def handle_data(self, data):
        self.text.append(data)


def test_a_basins_folder_renders_its_page(tmp_path, capsys):
    out = basins_folder(tmp_path / "b")
    assert main(["report", str(out)]) == 0
    assert "report.html" in capsys.readouterr().out
    page = Page((out / "report.html").read_text(encoding="utf-8"))
    text = " ".join(" ".join(page.text).split())
    assert {"basins", "basin-attractors"} <= page.ids
    assert any(src.startswith("data:image/png;base64,") for src in page.srcs)
    assert (out / "figures" / "basins.png").is_file() and not (out / "figures" / "basins.svg").exists()
    assert "62.5 %" in text and "31.2 %" in text and "P1" in text and "P2" in text
    assert "family" in text and "double sided" in text and "2.1 % of the initial states failed" in text
    assert "ω = 1.75" in text and "48 initial states" in text


def test_a_folder_with_neither_results_nor_basins_still_exits_2(tmp_path, capsys):
    (tmp_path / "empty").mkdir()
    assert main(["report", str(tmp_path / "empty")]) == 2
    assert "no results.zarr" in capsys.readouterr().err
