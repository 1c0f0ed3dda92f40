"""The floating-point contract across CPUs (README, "Floating point"):
located points agree within their tolerance and periodic orbits to the
integration's accuracy, not bit for bit, because Taichi compiles the
kernels for the host CPU (fused multiply-adds and vector width differ).

The reference is a run recorded on another machine and committed in
tests/data/cross_cpu_run.json, with the CPU it ran on; ``python
tests/test_floating_point.py`` records it anew on this machine. On the
machine that recorded it the comparison is bitwise by construction, so the
test proves something on every other CPU."""

from __future__ import annotations

import pytest
import json
import platform
import sys
from datetime import date
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))

import bevel_taichi as bt  # noqa: E402

RECORD = Path(__file__).parent / "data" / "cross_cpu_run.json"

#: The calibrated baseline's up-sweep over the grazing, the jump and the
#: P1 -> P2 on a coarse grid (a second of kernel time).
SPEC = {
    "name": "cross_cpu",
    "physical": {"m1": 16.2549, "m2": 27.2417, "K_b1": 1.78187e9, "K_b2": 2.06948e9,
                 "r1": 0.0242818, "zeta_b": 0.077294},
    "model": {"eps": 0.283774, "xi_p": 0.08, "b": 1.0, "b_j": 1.0},
    "sweep": {"omega": {"start": 0.45, "stop": 0.95, "num": 51}},
    "integration": {"steps_per_period": 128, "transient_periods": 300, "record_periods": 64,
                    "mode": "continuation", "direction": "up"},
    "analysis": {"floquet": False},
}
#: Relative agreement of a periodic orbit's x_n range across CPUs: the
#: fixed-step error is the same on every CPU, round-off differs (~1e-13
#: per step) and a stable orbit damps it.
ORBIT_RTOL = 1e-8


def _cpu() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def measure() -> dict:
    ds = bt.run_study(bt.load_study(SPEC), report=False)
    points = [{k: r[k] for k in ("kind", "omega", "omega_lo", "omega_hi", "from", "to")}
              for r in ds.attrs["summary"]["bifurcations"]]
    return {"omega": ds.omega.values.tolist(), "motion": ds.motion.values.tolist(),
            "x_n_min": ds.x_n_min.values.tolist(), "x_n_max": ds.x_n_max.values.tolist(),
            "bifurcations": points, "refine_tol": bt.load_study(SPEC).analysis.refine_tol}


@pytest.mark.slow
def test_a_run_recorded_on_another_cpu_is_reproduced_within_tolerance():
    want = json.loads(RECORD.read_text())
    got = measure()
    assert got["omega"] == want["omega"]
    # classes agree except next to a located point, where the last bits may
    # decide which side a grid point reads (a flip transient, a grazing orbit)
    omega = np.array(want["omega"])
    step = float(np.diff(omega).max())
    near = np.zeros(len(omega), dtype=bool)
    for p in want["bifurcations"]:
        near |= np.abs(omega - p["omega"]) <= step
    far = np.nonzero(~near)[0]
    assert len(far) >= len(omega) - 8
    assert [got["motion"][k] for k in far] == [want["motion"][k] for k in far]
    periodic = [k for k in far if want["motion"][k].startswith("P")]
    assert len(periodic) == len(far)
    np.testing.assert_allclose(np.array(got["x_n_min"])[periodic], np.array(want["x_n_min"])[periodic],
                               rtol=ORBIT_RTOL)
    np.testing.assert_allclose(np.array(got["x_n_max"])[periodic], np.array(want["x_n_max"])[periodic],
                               rtol=ORBIT_RTOL)
    assert [(p["kind"], p["from"], p["to"]) for p in got["bifurcations"]] == \
        [(p["kind"], p["from"], p["to"]) for p in want["bifurcations"]]
    for g, w in zip(got["bifurcations"], want["bifurcations"]):
        # a located point is known to its refined bracket: the two brackets overlap
        # once each is widened by the refinement tolerance
        tol = want["refine_tol"]
        assert g["omega_lo"] - tol <= w["omega_hi"] and w["omega_lo"] - tol <= g["omega_hi"], (g, w)


if __name__ == "__main__":
    bt.init("cpu")
    record = {"cpu": _cpu(), "machine": platform.machine(), "date": date.today().isoformat(), **measure()}
    RECORD.write_text(json.dumps(record, indent=1) + "\n")
    print(f"recorded {RECORD.name} on {record['cpu']}")
