"""Tangent dynamics and dense histories of single trajectories:
:func:`monodromy` and :func:`lyapunov_spectrum` drive 14 tangent vectors
(as 14 copies of a trajectory) for Floquet multipliers and the full
spectrum (QR re-orthonormalisation on the host, once per period);
:func:`trace` records every quantity at every step.
"""

from __future__ import annotations

import numpy as np

from .. import model
from . import backend
from .runner import NEVER, Runner, guarded, pad_rows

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


def monodromy(study, params_rows: np.ndarray, states: np.ndarray, periods: int) -> np.ndarray:
    """(m, 14, 14) monodromy matrices over ``periods`` periods, starting from
    ``states`` at a period start: column j is the image of e_j under the
    linearised flow (with the study's ``integration.switching``: the
    continuation's study copies ask for located steps). Their eigenvalues
    are the Floquet multipliers. Points run in blocks of
    :data:`MONODROMY_BLOCK`."""
    backend.ensure(study.arch)
    runner = Runner(study)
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


def lyapunov_spectrum(study, params_row: np.ndarray, state: np.ndarray, periods: int,
                      align: int = 20) -> np.ndarray:
    """All 14 Lyapunov exponents (descending, per unit t) of one trajectory:
    14 tangent vectors advanced one period at a time and re-orthonormalised by
    QR on the host; log|R_ii| summed over ``periods`` periods after ``align``."""
    backend.ensure(study.arch)
    runner = Runner(study)
    k = model.N_STATE
    b = _tangent_copies(study, params_row[None, :], state[None, :], runner)
    sums = np.zeros(k)
    for q in range(align + periods):
        guarded(runner.advance, b, q, 1, NEVER, tangent=True, renormalize=False)
        if b.status[:k].any():
            return np.full(k, np.nan)
        qm, r = np.linalg.qr(b.tangent[:k].T)
        if q >= align:
            sums += np.log(np.abs(np.diag(r)))
        b.tangent[:k] = qm.T
    T = 2 * np.pi / params_row[model.PARAM_INDEX["omega"]]
    return np.sort(sums / (periods * T))[::-1]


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
