"""Tangent dynamics and dense histories of trajectories:
:func:`monodromy` and :func:`lyapunov_spectra` drive 14 tangent vectors
(as 14 copies of a trajectory) for Floquet multipliers and the full
spectrum (QR re-orthonormalisation on the host, after blocks of periods);
:func:`trace` records every quantity at every step.
"""

from __future__ import annotations

import numpy as np

from .. import model
from . import backend
from .runner import NEVER, Runner, guarded, pad_rows

__all__ = ["MONODROMY_BLOCK", "lyapunov_spectra", "lyapunov_spectrum", "monodromy", "trace"]

def _tangent_copies(study, params_rows: np.ndarray, states: np.ndarray, runner: Runner):
    """A batch of 14 copies of each trajectory, copy j carrying e_j."""
    k = model.N_STATE
    b = runner.batch(np.repeat(params_rows, k, axis=0), np.repeat(states, k, axis=0))
    b.tangent[: len(params_rows) * k] = np.tile(np.eye(k), (len(params_rows), 1))
    return b


#: Points per monodromy batch (x 14 tangent copies, ~1.1 kB each): bounds the
#: memory of Floquet multipliers over a large grid (~64 MB per batch) while
#: keeping launches long.
MONODROMY_BLOCK = 4096


#: The switching of the monodromy runs: located, so that the multipliers are
#: those of a map as smooth as the exact one (a stepped RK4 map has kinks
#: where stage points straddle a switching surface, which move a multiplier
#: near +1 by about the square root of their size; docs/analysis.md, "Which
#: folds are smooth"). A fixed-step method only; rk45 keeps its own steps.
MONODROMY_SWITCHING = "located"


def monodromy(study, params_rows: np.ndarray, states: np.ndarray, periods: int,
              switching: str = MONODROMY_SWITCHING) -> np.ndarray:
    """(m, 14, 14) monodromy matrices over ``periods`` periods, starting from
    ``states`` at a period start: column j is the image of e_j under the
    linearised flow (``switching`` steps, default
    :data:`MONODROMY_SWITCHING`; the benchmark compares the two). Their
    eigenvalues are the Floquet multipliers. Points run in blocks of
    :data:`MONODROMY_BLOCK`."""
    backend.ensure(study.arch)
    runner = Runner(study, switching=switching)
    m, k = len(params_rows), model.N_STATE
    out = np.empty((m, k, k))
    for a in range(0, m, MONODROMY_BLOCK):
        z = min(a + MONODROMY_BLOCK, m)
        b = _tangent_copies(study, params_rows[a:z], states[a:z], runner)
        guarded(runner.advance, b, 0, periods, NEVER, tangent=True, renormalize=False)
        cols = b.tangent[: (z - a) * k].reshape(z - a, k, k)      # [point, copy j, component]
        out[a:z] = np.transpose(cols, (0, 2, 1))
        out[a:z][b.status[: (z - a) * k].reshape(z - a, k).any(axis=1)] = np.nan
    return out


#: Largest spread (natural log) that the diagonal of one re-orthonormalisation's
#: R may reach: over a block the tangent vectors' lengths part by exp of
#: it, and the weakest direction keeps about 16 - spread / ln 10 digits
#: (e^18 ~ 7e7: 8 of 16). A point's next block is as long as its last
#: block's spread rate allows.
QR_SPREAD = 18.0
#: Longest block of periods between re-orthonormalisations.
QR_BLOCK_MAX = 16


def lyapunov_spectrum(study, params_row: np.ndarray, state: np.ndarray, periods: int,
                      align: int = 20) -> np.ndarray:
    """All 14 Lyapunov exponents (descending, per unit t) of one
    trajectory: :func:`lyapunov_spectra` of one row."""
    return lyapunov_spectra(study, params_row[None, :], state[None, :], periods, align)[0]


def lyapunov_spectra(study, rows: np.ndarray, states: np.ndarray, periods: int, align: int = 20,
                     progress=None) -> np.ndarray:
    """(m, 14) Lyapunov spectra (descending, per unit t) of m trajectories
    in one batch: 14 tangent copies of each (Benettin et al. 1980), advanced
    in blocks of whole periods and re-orthonormalised by QR on the host at
    each block's end; log|R_ii| summed over ``periods`` periods after
    ``align``. A point's block grows while its exponents' spread allows
    (:data:`QR_SPREAD`, :data:`QR_BLOCK_MAX`; one period where they part
    fast), its blocks depend on its own growth alone, and the batch
    launches up to the next block end of any point: a point's spectrum is
    the same alone or in a batch. NaN rows for trajectories that fail."""
    backend.ensure(study.arch)
    runner = Runner(study, progress)
    m, k = len(rows), model.N_STATE
    b = _tangent_copies(study, rows, states, runner)
    sums, failed = np.zeros((m, k)), np.zeros(m, bool)
    total = align + periods
    last = np.zeros(m, dtype=np.int64)                    # each point's last re-orthonormalisation
    due = np.minimum(last + 1, total)                     # and its next
    q = 0                                                 # the batch's period
    while q < total:
        end = int(due.min())
        guarded(runner.advance, b, q, end - q, NEVER, tangent=True, renormalize=False)
        failed |= b.status[:m * k].reshape(m, k).any(axis=1)
        now = np.flatnonzero(due == end)
        diag = _reorthonormalise(b, now, failed, k)
        if end > align:
            sums[now] += diag
        with np.errstate(divide="ignore", invalid="ignore"):
            length = np.floor(QR_SPREAD * (end - last[now]) / np.ptp(diag, axis=1))
        length = np.clip(np.nan_to_num(length, nan=1.0, posinf=QR_BLOCK_MAX), 1, QR_BLOCK_MAX).astype(np.int64)
        last[now] = end
        due[now] = np.minimum(end + length, align if end < align else total)
        q = end
    T = 2 * np.pi / rows[:, model.PARAM_INDEX["omega"]]
    out = -np.sort(-sums / (periods * T[:, None]), axis=1)
    out[failed] = np.nan
    return out


def _reorthonormalise(b, points: np.ndarray, failed: np.ndarray, k: int) -> np.ndarray:
    """QR of the tangent vectors of ``points`` (copy j of a point is its
    column j): their Q written back, log|R_ii| returned, (len(points), k).
    A failed point's vectors are reset to the identity (its result is NaN)."""
    copies = (points[:, None] * k + np.arange(k)).ravel()
    cols = np.transpose(b.tangent[copies].reshape(len(points), k, k), (0, 2, 1))
    cols[failed[points]] = np.eye(k)
    qm, r = np.linalg.qr(cols)
    b.tangent[copies] = np.transpose(qm, (0, 2, 1)).reshape(len(points) * k, k)
    return np.log(np.abs(np.diagonal(r, axis1=1, axis2=2)))


def trace(study, params_row: np.ndarray, state: np.ndarray, periods: int) -> np.ndarray:
    """(periods * N, 17) dense history of every recordable quantity
    (model.RECORDABLE order) at the step starts of ``periods`` periods from
    ``state`` at a period start; fixed-step RK4 at the study's
    steps_per_period, whatever the study's method."""
    from ..kernels import sweep, tableaus

    backend.ensure(study.arch)
    n_steps = study.integration.steps_per_period
    out = np.zeros((1, periods * n_steps, len(model.RECORDABLE)))
    kernel = sweep.trace_kernel(tableaus.RK4)
    guarded(kernel, pad_rows(state[None, :], 1), pad_rows(params_row[None, :], 1),
           sweep.forcing_table(n_steps, tableaus.RK4), periods, out)
    return out[0]
