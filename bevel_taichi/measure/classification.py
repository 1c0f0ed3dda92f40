"""Classifying integrated rows, one way for every caller: the decision
rules of :func:`bevel_taichi.analysis.decide` on the recorded window and
the exponent with its standard error, then *converge or extend*.

A point left "UN" for a reason more integration can settle (``drifting``,
``period_margin``, ``exponent_uncertain``: :data:`EXTENDABLE`) is
integrated further from its final state, all such points of a batch in one
launch family, one more window of ``record_periods`` at a time, until it is
decided or its budget is spent. The budget is ``analysis.max_extra_periods``
when the spec gives one, else automatic (:func:`extra_budget`): up to
:data:`AUTO_WINDOWS` windows, less where the evidence says more time cannot
decide. A point undecided by its exponent alone stops as soon as its error
bar, narrowing as 1/sqrt(recorded time) (batch means), could not resolve
the exponent within twice the remaining budget (:func:`exponent_hopeless`):
weak chaos with an exponent near the threshold needs tens of thousands of
periods, and would otherwise spend the whole budget for nothing. Points
undecided by their samples (a decaying transient, a period missed by a
small margin) keep the whole budget: next to a flip their transient decays
by the multiplier per period, ever more slowly the nearer the flip. With
the Lyapunov exponent on, the extensions continue the window's aligned
tangent vector where the integration kept it (refinement points); where it
did not (a grid run's stored results hold no tangent), the first extension
aligns a fresh one over one window before recording (those periods count
against the budget). Per extended point:

* the stored window (Poincaré samples, window statistics, status, final
  state) is the last one integrated, the one that decided it;
* ``lle`` and ``lle_se`` pool the log growth of every recorded window's
  blocks (the exponent over all the time recorded, its batch-means error
  over all blocks), so extending narrows the error bar as 1/sqrt(time);
* ``extra_periods`` counts the periods integrated beyond the study's
  ``transient_periods + record_periods``; ``fail_time`` stays the time
  from the start.

``converged`` is False only for a point still "UN" for an extendable
reason when the budget ran out (without the exponent, ``exponent_uncertain``
is not extendable: more time gives no exponent); a point "UN" for another reason
(``negative_nonperiodic``, ``no_invariant_curve``) is a verdict that more
of the same window does not change, and counts as converged.

A period p > 1 is accepted only when every proper divisor d of p misses
its tolerance by more than the period test's margin (:func:`near_divisor`):
a P1 plus a slowly decaying free oscillation whose rotation per period is
near 1/8 returns after 8 periods within the tolerance, and would read as P8
in the model's linear limit.

``k01`` (the 0-1 test on the first recorded variable's samples) is
computed where the window holds at least :data:`K01_MIN_SAMPLES` samples
(NaN elsewhere): a cross-check stored per point, not a rule of the decision.
"""

from __future__ import annotations

import numpy as np

from .. import engine, model
from ..analysis import decide, k01
from ..analysis.decision import SE_LIMIT, Z, invariant_curves
from ..analysis.lyapunov import with_error
from ..analysis.resolution import MARGIN
from ..layout import lyap_block_periods

__all__ = ["AUTO_WINDOWS", "EXTENDABLE", "HOPELESS_AFTER", "K01_MIN_SAMPLES", "classify", "exponent",
           "exponent_hopeless", "extendable", "extra_budget", "near_divisor", "sample_atol", "verdict"]

EXTENDABLE = ("drifting", "period_margin", "exponent_uncertain")
#: Windows of ``record_periods`` an undecided point may be extended by when
#: the spec sets no ``max_extra_periods``: 4096 periods for the default
#: 64-period window, in which a flip transient with a multiplier of -0.999
#: falls 60-fold, and a weakly chaotic point's error bar narrows 8-fold.
AUTO_WINDOWS = 64
#: Recorded windows before a point may be judged hopeless (:func:`exponent_hopeless`).
HOPELESS_AFTER = 4
#: Fewest samples the 0-1 test is run on (on 64 it is unreliable).
K01_MIN_SAMPLES = 256
_OMEGA = model.PARAM_INDEX["omega"]
#: Raw arrays an extension replaces with the deciding window's.
_WINDOW = ("poincare", "stats", "status", "final_state")


def sample_atol(study) -> np.ndarray:
    """Absolute accuracy of the samples, one value per recorded variable
    (``analysis.period_atol``; docs/analysis.md says how it was measured)."""
    return np.full(len(study.record), float(study.analysis.period_atol))


def extra_budget(study) -> int:
    """``analysis.max_extra_periods``; when the spec leaves it open,
    :data:`AUTO_WINDOWS` x record_periods, of which a point undecided by its
    exponent spends only what can decide it (module docs)."""
    a = study.analysis
    if a.max_extra_periods is None:
        return AUTO_WINDOWS * study.integration.record_periods
    return int(a.max_extra_periods)


def exponent_hopeless(lle, se, curve, recorded, remaining, *, z: float, floor: float, window: int,
                      se_limit: float = SE_LIMIT) -> np.ndarray:
    """Rows whose exponent cannot be resolved within the budget left. The
    error bar ``se`` over ``recorded`` periods narrows as 1/sqrt(time);
    resolving needs z se below a width w (:func:`analysis.decide`'s rules):
    |lle| where that exceeds ``floor`` (a non-zero exponent), else
    ``se_limit`` for samples on invariant curves (a torus: QP) and ``floor``
    for the rest (an exponent zero at the chaos threshold). That takes
    ``recorded`` (z se / w)^2 periods in all; hopeless when it exceeds twice
    what ``recorded + remaining`` gives (se from few blocks is itself
    uncertain by about a quarter), and only once :data:`HOPELESS_AFTER`
    windows are recorded (a transient still dying inflates the first
    windows' error bar and hides an invariant curve)."""
    lle, se = np.asarray(lle, dtype=float), np.asarray(se, dtype=float)
    width = np.where(np.abs(lle) > floor, np.abs(lle), np.where(curve, se_limit, floor))
    with np.errstate(invalid="ignore", divide="ignore"):
        need = recorded * (z * se / width) ** 2
    return np.isfinite(need) & (need > 2 * (recorded + remaining)) & (recorded >= HOPELESS_AFTER * window)


def exponent(study, params: np.ndarray, blocks: np.ndarray | None, lle,
             sizes: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(lle, se) per row from per-block log growth: blocks of ``sizes``
    periods, by default whole windows of ``lyap_block_periods`` each; NaN se
    (and the given ``lle``) without at least 2 blocks."""
    n = params.shape[0]
    if lle is None:
        return np.full(n, np.nan), np.full(n, np.nan)
    if blocks is None or blocks.shape[-1] < 2:
        return np.asarray(lle, dtype=float), np.full(n, np.nan)
    if sizes is None:
        sizes = lyap_block_periods(study.integration.record_periods)
        sizes = np.tile(sizes, blocks.shape[-1] // len(sizes))
    return with_error(blocks, sizes, 2 * np.pi / params[:, _OMEGA])


def verdict(study, poincare, lle, se, status) -> dict[str, np.ndarray]:
    """motion, period, reason per row (``analysis.decide`` with the study's
    settings), a period p > 1 whose divisor lag nearly fits made
    ``period_margin`` (:func:`near_divisor`)."""
    a = study.analysis
    got = decide(poincare, lle, se, atol=sample_atol(study), rtol=a.period_rtol,
                 max_period=a.max_period, floor=a.chaos_threshold, diverged=status != 0,
                 var_axis=-2)
    doubt = near_divisor(poincare, got["period"], sample_atol(study), a.period_rtol)
    got["motion"][doubt], got["reason"][doubt], got["period"][doubt] = "UN", "period_margin", 0
    got["motion"][status > 1] = "FAIL"        # DIV is status 1 (diverged) alone
    return got


def near_divisor(poincare: np.ndarray, period: np.ndarray, atol, rtol: float,
                 margin: float = MARGIN) -> np.ndarray:
    """True where period p > 1 fits but a proper divisor d of p misses its
    tolerance by less than ``margin``: the samples are a d-periodic orbit
    plus a decaying transient whose rotation happens to return after p
    periods (a lightly damped mode), not yet a p-periodic orbit. Such a
    point is left undecided and extended; a genuine period-p orbit whose
    sub-orbits are split by more than ``margin`` tolerances is kept.
    ``poincare``: (n, n_vars, n_samples)."""
    tol = np.asarray(atol, dtype=float) + rtol * np.ptp(poincare, axis=-1)   # (n, n_vars)
    out = np.zeros(period.shape, dtype=bool)
    for p in np.unique(period[period > 1]):
        rows = np.nonzero(period == p)[0]
        x = poincare[rows]
        for d in (d for d in range(1, int(p)) if p % d == 0):
            miss = (np.abs(x[..., d:] - x[..., :-d]).max(axis=-1) / tol[rows]).max(axis=-1)
            out[rows[miss <= margin]] = True
    return out


def classify(study, params: np.ndarray, out: dict, *, lyapunov: bool) -> dict[str, np.ndarray]:
    """Classify the rows of ``out`` (an integration's raw dict), extending
    the undecided ones (module docs). ``out``'s arrays of extended rows are
    overwritten in place with the deciding window (``lle`` pooled).
    Returns motion, period, reason, lle_se, converged, extra_periods, k01."""
    se = exponent(study, params, out.get("lyap_blocks"), out.get("lle"))[1]
    lle = out.get("lle")   # the window's running sum, as the kernels give it
    got = verdict(study, out["poincare"], np.nan if lle is None else lle, se, out["status"])
    extra = np.zeros(len(params), dtype=np.int64)
    reasons = extendable(lyapunov)
    _extend(study, params, out, got, se, extra, lyapunov, reasons)
    got["lle_se"] = se
    got["extra_periods"] = extra
    got["converged"] = ~((got["motion"] == "UN") & np.isin(got["reason"], reasons))
    got["k01"] = _k01(out["poincare"])
    return got


def extendable(lyapunov: bool) -> tuple[str, ...]:
    """The reasons an extension may settle: without the exponent, more time
    cannot settle ``exponent_uncertain``."""
    return EXTENDABLE if lyapunov else tuple(r for r in EXTENDABLE if r != "exponent_uncertain")


def _extend(study, params, out, got, se, extra, lyapunov: bool, reasons) -> None:
    """The extension loop of :func:`classify` (module docs), in place. Round
    k integrates 2^k windows (bounded by the budget left), of which the
    last is recorded and judged and all add their log growth to the
    exponent: a point decided after w windows costs at most 2 w, in about
    log2 w rounds rather than w (the rounds of a few rows are launch-bound)."""
    budget = extra_budget(study)
    record = study.integration.record_periods
    active = np.nonzero((got["motion"] == "UN") & np.isin(got["reason"], reasons))[0]
    blocks = out.get("lyap_blocks")
    pool = blocks[active] if lyapunov and blocks is not None else np.zeros((active.size, 0))
    sizes = np.tile(lyap_block_periods(record), pool.shape[1] // len(lyap_block_periods(record)))
    kept = out.get("final_tangent")
    tangents = kept[active] if lyapunov and kept is not None else None
    windows = 1
    while active.size:
        align = record if lyapunov and tangents is None else 0
        windows = min(windows, (budget - extra[active[0]] - align) // record)
        if windows < 1:
            break
        ext = engine.extend_rows(study, params[active], out["final_state"][active], tangents,
                                 lyapunov=lyapunov, windows=windows)
        extra[active] += ext["periods"]
        for key in _WINDOW:
            out[key][active] = ext[key]
        failed = ext["status"] != 0
        start = study.integration.transient_periods + record + extra[active] - ext["periods"]
        out["fail_time"][active] = np.where(
            failed, ext["fail_time"] + start * 2 * np.pi / params[active, _OMEGA], np.nan)
        lle = np.full(active.size, np.nan)
        if lyapunov:
            pool = np.concatenate([pool, ext["lyap_blocks"]], axis=1)
            sizes = np.concatenate([sizes, ext["block_periods"]])
            lle, se[active] = exponent(study, params[active], pool, ext["lle"], sizes)
            out["lle"][active] = lle
            tangents = ext["tangent"]
        now = verdict(study, ext["poincare"], lle, se[active], ext["status"])
        for key in ("motion", "period", "reason"):
            got[key][active] = now[key]
        keep = (now["motion"] == "UN") & np.isin(now["reason"], reasons)
        if lyapunov and study.analysis.max_extra_periods is None:
            keep &= ~_hopeless(study, ext["poincare"], now["reason"], lle, se[active],
                               float(sizes.sum()), budget - extra[active])
        active, pool = active[keep], pool[keep]
        tangents = tangents[keep] if tangents is not None else None
        windows *= 2


def _hopeless(study, poincare, reason, lle, se, recorded, remaining) -> np.ndarray:
    """:func:`exponent_hopeless` for the rows ``exponent_uncertain``."""
    out = reason == "exponent_uncertain"
    if out.any():
        curve = invariant_curves(poincare[out], var_axis=-2)
        out[out] = exponent_hopeless(lle[out], se[out], curve, recorded, remaining[out], z=Z,
                                     floor=study.analysis.chaos_threshold,
                                     window=study.integration.record_periods)
    return out


def _k01(poincare: np.ndarray) -> np.ndarray:
    """K of the 0-1 test on the first recorded variable, NaN where the
    window is shorter than :data:`K01_MIN_SAMPLES`."""
    n = poincare.shape[0]
    if poincare.shape[-1] < K01_MIN_SAMPLES:
        return np.full(n, np.nan)
    return k01(poincare[:, 0, :])
