"""Explicit Runge–Kutta methods as data (Butcher tableaus).

The kernels read these: a tableau with an embedded error estimate
(``b_error``) runs in the adaptive kernel (:mod:`.adaptive`), one without in
the fixed-step kernel (:mod:`.fixed`), so adding a method means adding a
tableau to :data:`METHODS`, not a kernel. :class:`StepControl` holds the
adaptive kernel's step-size controller constants. References: Hairer, Nørsett & Wanner,
*Solving ODEs I*, Table II.1.1 (classic RK4) and Table II.5.2 (Dormand–Prince
5(4), the coefficients of scipy's RK45 / MATLAB's ode45).
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["DOPRI5", "METHODS", "RK4", "STEP_CONTROL", "ButcherTableau", "StepControl"]


@dataclass(frozen=True)
class ButcherTableau:
    """c (nodes), a (strictly lower triangular rows), b (solution weights);
    ``b_error`` = b - b_hat for an embedded pair (None for fixed-step only)."""

    name: str
    order: int
    c: tuple[float, ...]
    a: tuple[tuple[float, ...], ...]
    b: tuple[float, ...]
    b_error: tuple[float, ...] | None = None
    fsal: bool = False  # last stage equals the first stage of the next step

    @property
    def stages(self) -> int:
        return len(self.c)

    @property
    def adaptive(self) -> bool:
        """True for an embedded pair (runs in the adaptive kernel)."""
        return self.b_error is not None

    def __post_init__(self):
        s = len(self.c)
        if len(self.a) != s or len(self.b) != s or any(len(r) != i for i, r in enumerate(self.a)):
            raise ValueError(f"{self.name}: tableau shapes do not match {s} stages")
        for i, row in enumerate(self.a):
            if abs(sum(row) - self.c[i]) > 1e-14:
                raise ValueError(f"{self.name}: row {i} of a does not sum to c[{i}]")
        if self.fsal and (tuple(self.a[-1]) + (0.0,) != tuple(self.b) or self.c[-1] != 1.0):
            raise ValueError(f"{self.name}: FSAL needs b = (last row of a, 0) and c[-1] = 1 "
                             f"(the last stage is taken at the solution)")


RK4 = ButcherTableau(
    name="rk4",
    order=4,
    c=(0.0, 0.5, 0.5, 1.0),
    a=((), (0.5,), (0.0, 0.5), (0.0, 0.0, 1.0)),
    b=(1 / 6, 1 / 3, 1 / 3, 1 / 6),
)

_DP_B = (35 / 384, 0.0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84, 0.0)
_DP_BHAT = (5179 / 57600, 0.0, 7571 / 16695, 393 / 640, -92097 / 339200, 187 / 2100, 1 / 40)

DOPRI5 = ButcherTableau(
    name="rk45",
    order=5,
    c=(0.0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1.0, 1.0),
    a=(
        (),
        (1 / 5,),
        (3 / 40, 9 / 40),
        (44 / 45, -56 / 15, 32 / 9),
        (19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729),
        (9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656),
        (35 / 384, 0.0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84),
    ),
    b=_DP_B,
    b_error=tuple(b - bh for b, bh in zip(_DP_B, _DP_BHAT)),
    fsal=True,
)

#: The methods a study may name (``integration.method``), by name.
METHODS: dict[str, ButcherTableau] = {t.name: t for t in (RK4, DOPRI5)}


@dataclass(frozen=True)
class StepControl:
    """Step-size controller of the adaptive kernel. After a step with error
    norm e the next step is h * safety * e^(-1/order), at most ``max_growth``
    times h after an accepted step and at least ``min_shrink`` times h after
    a rejected one; ``error_floor`` keeps e^(-1/order) finite for e = 0.
    Steps are capped at ``max_step_fraction`` of the period, which keeps
    omega h <= pi/8, where the kernel's stage-angle series is exact to
    rounding. A lane whose step falls below ``underflow_fraction`` of the
    period fails (step underflow)."""

    safety: float = 0.9
    max_growth: float = 5.0
    min_shrink: float = 0.2
    error_floor: float = 1e-10
    max_step_fraction: float = 1.0 / 16.0
    underflow_fraction: float = 1e-13


#: The controller the adaptive kernel uses.
STEP_CONTROL = StepControl()
