"""Period detection at the resolution the samples have, with drift and
margin flags.

:func:`resolve_period` is the period test of ``periodicity.detect_period``
with the tolerance set by the attractor alone: lag p is accepted when, for
every recorded variable,

    max_k |x_{k+p} - x_k| <= atol + rtol * ptp(x)

where ``atol`` is the caller's absolute accuracy of the samples (the
integration error plus round-off, in the variable's units; scalar or one
value per variable) and ptp the variable's peak-to-peak over the window.
No offset such as |mean(x)| or one length unit enters: a P2 whose two
samples differ by 3e-4 around a mean of 1, repeating to 1e-13, is P2. The
price is that the result is only as good as ``atol``: an ``atol`` below the
true sample accuracy turns noisy periodic points non-periodic (they come
back ``undecided`` when the miss is within ``margin`` of the tolerance).

Besides the period, per point:

``drifting``  the window is still a transient: at the best lag q (the one
              with the smallest miss relative to its tolerance) the signed
              returns x_{k+q} - x_k of some variable that exceed the
              tolerance (at least a quarter of them) all share one sign
              (a monotone creep, or a monotone approach to an orbit), or
              their magnitudes shrink steadily (the largest return of each
              quarter of the window below the previous quarter's over
              ``shrink``, default 1.5: an oscillating approach). Chaos and
              tori return with both signs and without a trend; measured on
              the logistic map at 41 r in [3.6, 4] (intermittency next to
              the period-3 window included) and 200 rotations, 64 samples:
              no false drift (``test_chaos_and_tori_do_not_read_as_drift``
              in tests/analysis/test_resolution.py).
``undecided`` no period, but the best lag misses its tolerance by less than
              the factor ``margin`` (default 10): a tighter integration or
              a longer window may still make it periodic.
``miss``      the best lag's miss over its tolerance (>= 0; <= 1 periodic).

A decaying flip transient is not a period doubling. Next to a flip, on
its stable side, the orbit of period h has a multiplier near -1 (-0.983 on
the calibrated seed baseline 0.0019 below its doubling), and a trajectory
approaching it alternates with a splitting x_{k+h} - x_k that shrinks by
that multiplier each h samples. Its lag-2h returns are the splitting times
(1 - mu^2), a few hundredths of it, and can pass the tolerance while the
splitting halves within the window. So a window accepted at an even period
p is tested for a flip transient towards p/2 (:func:`_flip_decays`): the
mean lag-(p/2) return, in tolerances and the largest over the variables,
taken over each quarter of the window, falls from quarter to quarter, the
last quarter's is below the first's over ``flip_decay`` (default 1.2), and
by more than one tolerance. Such a window is no period (``drifting``: the
extension integrates it further, and a later window, its splitting within
tolerance, reads p/2). Why these bounds: a genuine period p keeps its
splitting, and sample errors within a tolerance move a quarter's mean of
15 returns (64 samples) by about 0.15 tolerance (uniform errors), so a fall
of more than one tolerance through four falling quarters is a trend, not
noise. A geometric decay mu^k falls by |mu|^(-3n/4) between the first and
last quarters of n samples: 2.25 in the seed-baseline example (64
samples), 1.62 for the logistic map at r = 2.99 (mu = -0.99). A factor F
flags |mu| <= F^(-4/(3n)): 0.9916 at 1.5, 0.9962 at 1.2, 0.9980 at 1.1
(n = 64). The smaller F, the nearer the flip the decay is seen, but the
slower the decays it sends to the extension: over seed_baseline's budget
of 640 extra periods the slowest one flagged falls 11x at 1.2, enough to
bring a splitting of 10 tolerances within one (below 10 the classification
leaves an even period undecided anyway,
``measure.classification.near_divisor``), and only 3.6x at 1.1, which
leaves points of ci_check's grid undecided (the factors compared on the
shipped studies: benchmarks/NOTES.md, "Decaying flip transients"). Nearer
the flip than F resolves, the window stays period p. A splitting that grows (a period-p
orbit being born, the far side of the flip) is period p. Tested on the
logistic map at r = 2.99 and 3.01, a steady splitting of 1e-5 and a
decaying P4 alternation on a P2 (``test_flip_transient_*`` in
tests/analysis/test_resolution.py).

Limits: as for every finite-window test, a torus whose rotation number is
within about rtol / (pi q) of a rational m/q (q <= max_period) is period q;
a drift below the tolerance is not seen (it does not spoil the period); a
window of fewer than 8 returns at the best lag gives ``drifting`` False.
Pure numpy, vectorised over points (the loop is over lags).
"""

from __future__ import annotations

import numpy as np

from .periodicity import as_points

__all__ = ["FLIP_DECAY", "MARGIN", "SHRINK", "resolve_period"]

#: Miss factor below which a failed period test is "undecided".
MARGIN = 10.0
#: Quarter-to-quarter ratio of the largest returns that reads as a transient.
SHRINK = 1.5
#: First-to-last-quarter fall of the half-period splitting that reads as a
#: decaying flip transient (module docs).
FLIP_DECAY = 1.2
#: The fall must also exceed this many tolerances (more than sample errors
#: within a tolerance move a quarter's mean).
_FLIP_NOISE = 1.0
_MIN_RETURNS = 8


def _tolerance(x: np.ndarray, rtol: float, atol) -> np.ndarray:
    """atol + rtol * ptp per variable: shape (..., n_vars)."""
    a = np.broadcast_to(np.asarray(atol, dtype=float), x.shape[-2:-1])
    if np.any(a < 0) or rtol < 0:
        raise ValueError("atol and rtol must be >= 0")
    return a + rtol * np.ptp(x, axis=-1)


def _creeps(ret: np.ndarray, tol: np.ndarray) -> np.ndarray:
    """Signed returns (..., n_vars, m): for some variable, at least a quarter
    of the returns exceed the tolerance and all of those share one sign."""
    big = np.abs(ret) > tol[..., None]
    pos = ((ret > 0) & big).any(axis=-1)
    neg = ((ret < 0) & big).any(axis=-1)
    enough = big.sum(axis=-1) >= max(1, ret.shape[-1] // 4)
    return (enough & (pos != neg)).any(axis=-1)


def _shrinks(ret: np.ndarray, shrink: float) -> np.ndarray:
    """Return magnitudes (max over variables) falling steadily: the maximum
    of each quarter of the returns below the previous quarter's over
    ``shrink``. A laminar phase of intermittent chaos lowers one quarter,
    not every one."""
    mag = np.abs(ret).max(axis=-2)
    q = mag.shape[-1] // 4
    peaks = np.stack([mag[..., i * q:(i + 1) * q].max(axis=-1) for i in range(4)], axis=-1)
    return (peaks[..., 1:] * shrink < peaks[..., :-1]).all(axis=-1)


def _flip_decays(x: np.ndarray, tol: np.ndarray, p: int, decay: float) -> np.ndarray:
    """Points (..., n_vars, n) accepted at even period ``p`` whose lag-(p/2)
    splitting, in tolerances and the largest over the variables, falls
    steadily (module docs): each quarter's mean below the previous one's,
    the first over the last above ``decay`` and ahead by more than
    :data:`_FLIP_NOISE` tolerances. Quarters hold whole multiples of p/2
    returns, so that a steady period-p orbit gives equal quarter means."""
    h = p // 2
    with np.errstate(divide="ignore", invalid="ignore"):
        mag = (np.abs(x[..., h:] - x[..., :-h]) / tol[..., None]).max(axis=-2)
    q = mag.shape[-1] // 4
    q -= q % h
    if q < 2:
        return np.zeros(mag.shape[:-1], dtype=bool)
    means = np.stack([mag[..., i * q:(i + 1) * q].mean(axis=-1) for i in range(4)], axis=-1)
    steady = (means[..., 1:] < means[..., :-1]).all(axis=-1)
    first, last = means[..., 0], means[..., -1]
    return steady & (first > decay * last) & (first - last > _FLIP_NOISE)


def resolve_period(samples, *, atol, rtol: float = 1e-3, max_period: int = 32,
                   var_axis: int | None = None, margin: float = MARGIN,
                   shrink: float = SHRINK, flip_decay: float = FLIP_DECAY) -> dict[str, np.ndarray]:
    """Period per point at the samples' resolution (see module docs).

    ``samples``: (..., n_samples), or with ``var_axis`` one axis of
    variables; ``atol``: absolute sample accuracy, scalar or per variable.
    Returns a dict of arrays of the leading shape: ``period`` (int, 0: none
    found or diverged), ``drifting`` and ``undecided`` (bool, False where a
    period was found or the point diverged), ``miss`` (float, NaN where
    diverged) and ``lag`` (the best lag, 0 where diverged). Only lags
    p <= n_samples // 2 are tested. An even period whose half-period
    splitting decays by ``flip_decay`` or more is a flip transient:
    ``period`` 0 and ``drifting`` (module docs).
    """
    if max_period < 1:
        raise ValueError("max_period must be >= 1")
    x = as_points(samples, var_axis)
    lead, n = x.shape[:-2], x.shape[-1]
    top = min(int(max_period), n // 2)
    finite = np.isfinite(x).all(axis=(-2, -1))
    xs = np.where(finite[..., None, None], x, 0.0)
    tol = _tolerance(xs, rtol, atol)
    period = np.zeros(lead, dtype=np.int64)
    best = np.full(lead, np.inf)
    lag = np.zeros(lead, dtype=np.int64)
    drifting = np.zeros(lead, dtype=bool)
    transient = np.zeros(lead, dtype=bool)   # flip transients (_flip_decays)
    open_ = finite.copy()
    with np.errstate(divide="ignore", invalid="ignore"):
        for p in range(1, top + 1):
            ret = xs[..., p:] - xs[..., :-p]
            err = np.abs(ret).max(axis=-1)
            miss = np.where(err <= tol, err / np.where(tol > 0, tol, 1.0),
                            err / tol).max(axis=-1)
            fits = open_ & (miss <= 1.0)
            if p % 2 == 0 and fits.any():
                flip = np.zeros(lead, dtype=bool)
                flip[fits] = _flip_decays(xs[fits], tol[fits], p, flip_decay)
                transient, open_, fits = transient | flip, open_ & ~flip, fits & ~flip
            period[fits] = p
            better = open_ & (miss < best)
            best[better], lag[better] = miss[better], p
            if ret.shape[-1] >= _MIN_RETURNS:
                drift = _creeps(ret, tol) | _shrinks(ret, shrink)
            else:
                drift = np.zeros(lead, dtype=bool)
            drifting[better] = drift[better]
            open_ &= ~fits
    periodic = period > 0
    drifting = (drifting | transient) & ~periodic & finite
    undecided = finite & ~periodic & (best <= margin)
    best = np.where(finite, best, np.nan)
    return {"period": period, "drifting": drifting, "undecided": undecided,
            "miss": best, "lag": np.where(finite, lag, 0)}
