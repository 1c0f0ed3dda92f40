"""What every contender integrates, and the conventions it shares with the
Taichi kernel (bevel_taichi/kernels/sweep.py, docs/model.md):

* the default model, omega swept linearly (0.1..2.5 for the throughput grid),
  every trajectory from the static equilibrium;
* classic RK4 with h = T/steps_per_period, T = 2 pi/omega;
* ``transient`` periods, then ``record`` periods in which the observers run:
  the Poincaré sample x_n at every period start and, at every step start, the
  window statistics of layout.STATS_FIELDS up to the impact columns (x_n
  and F min/max/sum of squares, weight, time separated, bearing-gap minima:
  the first N_STATS columns), weight 1/steps_per_period. The project's
  kernel also counts impacts (layout.IMPACT_FIELDS); the benchmark times it
  without them against the peers, and with them as a row of its own;
* once per period, a trajectory whose |state|_1 exceeds ``bound`` (or is not
  finite) is marked diverged and its state zeroed.

The per-trajectory constants are derived once per run on the host
(:func:`coefficients`, the products the Taichi kernel forms in
``rhs.coefficients``); contenders index them with the ``C_*`` constants.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from bevel_taichi import model

N_STATE = model.N_STATE
#: window statistics every contender computes: layout.STATS_FIELDS before
#: the impact columns
N_STATS = 14
#: steps per period of every figure (the project's default)
STEPS_PER_PERIOD = 256

# Column of each derived constant in the (n, N_COEF) coefficient array.
(C_A1, C_A2, C_A3, C_K1X, C_K1Y, C_K1Z, C_K2X, C_K2Y, C_K2Z,
 C_T1X, C_T1Y, C_T1Z, C_T2X, C_T2Y, C_T2Z,
 C_M1A1, C_M1A2, C_M1A3, C_M2A1, C_M2A2, C_M2A3,
 C_TXP, C_KM, C_KME, C_EM, C_EMW, C_CPSI, C_SPSI, C_CPHI, C_SPHI, C_CPA, C_SPA,
 C_FG, C_FA, C_B, C_BJ, C_OMEGA, C_PSI1, C_PHI, C_PHIA) = range(40)
N_COEF = 40


def coefficients(params: np.ndarray) -> np.ndarray:
    """(n, N_COEF) per-trajectory constants from (n, 29) parameter rows."""
    p = {k: params[:, i] for i, k in enumerate(model.PARAM_NAMES)}
    cols = [p["a1"], p["a2"], p["a3"], p["k1x"], p["k1y"], p["k1z"], p["k2x"], p["k2y"], p["k2z"],
            2 * p["xi1x"], 2 * p["xi1y"], 2 * p["xi1z"], 2 * p["xi2x"], 2 * p["xi2y"], 2 * p["xi2z"],
            p["mu1"] * p["a1"], p["mu1"] * p["a2"], p["mu1"] * p["a3"],
            p["mu2"] * p["a1"], p["mu2"] * p["a2"], p["mu2"] * p["a3"],
            2 * p["xi_p"], p["k_m"], p["k_m"] * p["eps"], p["e_m"], p["e_m"] * p["omega"],
            np.cos(p["psi1"]), np.sin(p["psi1"]), np.cos(p["phi"]), np.sin(p["phi"]),
            np.cos(p["phi_a"]), np.sin(p["phi_a"]),
            p["f_g"], p["f_a"], p["b"], p["b_j"], p["omega"], p["psi1"], p["phi"], p["phi_a"]]
    return np.ascontiguousarray(np.stack(cols, axis=1))


def forcing_table(steps_per_period: int) -> np.ndarray:
    """(N, 4, 2): (cos, sin)(2 pi (n + c_s)/N) at RK4 stage s of step n, the
    same table the Taichi kernel reads (sweep.forcing_table)."""
    c = np.array([0.0, 0.5, 0.5, 1.0])
    theta = 2.0 * np.pi * (np.arange(steps_per_period)[:, None] + c[None, :]) / steps_per_period
    return np.ascontiguousarray(np.stack([np.cos(theta), np.sin(theta)], axis=-1))


@dataclass
class Problem:
    params: np.ndarray          # (n, 29) in model.PARAM_NAMES order
    states: np.ndarray          # (n, 14) initial states
    transient: int
    record: int
    steps_per_period: int = STEPS_PER_PERIOD
    bound: float = 1e6
    table: np.ndarray = field(init=False)

    def __post_init__(self):
        self.params = np.ascontiguousarray(self.params, dtype=np.float64)
        self.states = np.ascontiguousarray(self.states, dtype=np.float64)
        self.table = forcing_table(self.steps_per_period)

    @property
    def n(self) -> int:
        return self.params.shape[0]

    @property
    def periods(self) -> int:
        return self.transient + self.record

    @property
    def rk_steps(self) -> float:
        """Trajectory RK steps of the whole window."""
        return float(self.n) * self.periods * self.steps_per_period

    @property
    def omega(self) -> np.ndarray:
        return self.params[:, model.PARAM_INDEX["omega"]]

    @classmethod
    def at(cls, omegas, transient: int, record: int, **kw) -> "Problem":
        """Default model at the given omegas, from the static equilibrium."""
        omegas = np.asarray(omegas, dtype=float)
        params = np.tile([model.DEFAULTS[k] for k in model.PARAM_NAMES], (len(omegas), 1))
        params[:, model.PARAM_INDEX["omega"]] = omegas
        cols = {k: params[:, i] for i, k in enumerate(model.PARAM_NAMES)}
        return cls(params, model.static_equilibrium(cols), transient, record, **kw)

    @classmethod
    def sweep(cls, n: int, transient: int, record: int, lo: float = 0.1, hi: float = 2.5,
              **kw) -> "Problem":
        """The throughput grid: n trajectories, omega linearly in [lo, hi]."""
        return cls.at(np.linspace(lo, hi, n), transient, record, **kw)

    def subset(self, idx) -> "Problem":
        return Problem(self.params[idx], self.states[idx], self.transient, self.record,
                       self.steps_per_period, self.bound)


@dataclass
class Out:
    """A contender's results. ``poincare`` (n, record): x_n at the period
    starts of the recording window; ``stats`` (n, 14 or more) in
    layout.STATS_FIELDS order, the first N_STATS compared (None where a
    contender does not compute them); ``rk_steps``: trajectory
    RK steps taken (adaptive ones count attempted steps)."""

    poincare: np.ndarray
    stats: np.ndarray | None
    status: np.ndarray | None
    rk_steps: float
    extra: dict = field(default_factory=dict)


def fresh_stats(n: int) -> np.ndarray:
    """Initial stats rows (the kernel's init_outputs convention)."""
    s = np.zeros((n, N_STATS))
    s[:, [0, 3]] = np.inf
    s[:, [1, 4]] = -np.inf
    s[:, 8:] = np.inf
    return s


TWO_PI = 2.0 * math.pi
