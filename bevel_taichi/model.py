"""The restored 7-DOF bevel-gear model: parameter names, defaults, symbols,
the physical -> dimensionless mapping and the static equilibrium.

This module is the project's glossary. A model parameter has one name
everywhere: the YAML key, the Python keyword argument, the coordinate in
``results.zarr`` and (through :data:`SYMBOLS`) the label in a report.

Equations (dimensionless time t, dots are d/dt; see docs/model.md)::

    f(X; B) = X - B (X > B),  0 (|X| <= B),  X + B (X < -B)
    x_n = a1 (x1 - x2) + a2 (y1 - y2) - a3 (z1 - z2) + th - e_m cos(omega t + psi1)
    F   = 2 xi_p dx_n/dt + k_m [1 + eps cos(omega t + phi)] f(x_n; b)
    x1'' + 2 xi1x x1' + k1x f(x1; b_j) + mu1 a1 F = 0      (y1: a2, z1: -a3)
    x2'' + 2 xi2x x2' + k2x f(x2; b_j) - mu2 a1 F = 0      (y2: -a2, z2: +a3)
    th'' + F = f_g - f_a cos(omega t + phi_a)

Nothing here knows about Taichi or YAML.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np

__all__ = ["DEFAULTS", "DERIVED_NAMES", "DESCRIPTIONS", "N_STATE", "PARAM_INDEX", "PARAM_NAMES", "PHYSICAL_FIELDS",
           "PINION_TEETH", "RECORDABLE", "STATE_NAMES", "SYMBOLS", "PhysicalData", "Units", "gap", "mesh_normal_coords",
           "parameters", "static_equilibrium", "units"]

#: The 14 state variables, in storage order: 7 displacements, then 7 velocities.
STATE_NAMES: tuple[str, ...] = (
    "x1", "y1", "z1", "x2", "y2", "z2", "th",
    "vx1", "vy1", "vz1", "vx2", "vy2", "vz2", "vth",
)
N_STATE = len(STATE_NAMES)

#: Derived quantities a study may record besides the state variables.
DERIVED_NAMES: tuple[str, ...] = ("x_n", "v_n", "F")
RECORDABLE: tuple[str, ...] = DERIVED_NAMES + STATE_NAMES

#: Model parameters, in the order the kernels store them. This order is a
#: contract between :mod:`bevel_taichi.grid` and the kernels.
PARAM_NAMES: tuple[str, ...] = (
    "a1", "a2", "a3",
    "k1x", "k1y", "k1z", "k2x", "k2y", "k2z",
    "xi1x", "xi1y", "xi1z", "xi2x", "xi2y", "xi2z",
    "mu1", "mu2",
    "xi_p", "k_m", "eps", "phi",
    "e_m", "psi1",
    "f_g", "f_a", "phi_a",
    "b", "b_j",
    "omega",
)
PARAM_INDEX = {name: i for i, name in enumerate(PARAM_NAMES)}

#: How each parameter is rendered in a report (the only place a symbol lives).
SYMBOLS: dict[str, str] = {
    "a1": "a₁", "a2": "a₂", "a3": "a₃",
    "k1x": "k₁ₓ", "k1y": "k₁ᵧ", "k1z": "k₁𝓏", "k2x": "k₂ₓ", "k2y": "k₂ᵧ", "k2z": "k₂𝓏",
    "xi1x": "ξ₁ₓ", "xi1y": "ξ₁ᵧ", "xi1z": "ξ₁𝓏", "xi2x": "ξ₂ₓ", "xi2y": "ξ₂ᵧ", "xi2z": "ξ₂𝓏",
    "mu1": "μ₁", "mu2": "μ₂",
    "xi_p": "ξₚ", "k_m": "kₘ", "eps": "ε", "phi": "φ",
    "e_m": "eₘ", "psi1": "ψ₁",
    "f_g": "f_g", "f_a": "f_a", "phi_a": "φ_a",
    "b": "b", "b_j": "b_j",
    "omega": "ω",
    "x_n": "xₙ", "v_n": "ẋₙ", "F": "F",
}

#: One-line descriptions, used by docs, `validate` and the report's parameter table.
DESCRIPTIONS: dict[str, str] = {
    "a1": "mesh-normal direction cosine of the x (tangential) translations",
    "a2": "mesh-normal direction cosine of the y (radial) translations",
    "a3": "mesh-normal direction cosine of the z (axial) translations",
    "k1x": "pinion bearing stiffness, x", "k1y": "pinion bearing stiffness, y",
    "k1z": "pinion bearing stiffness, z", "k2x": "wheel bearing stiffness, x",
    "k2y": "wheel bearing stiffness, y", "k2z": "wheel bearing stiffness, z",
    "xi1x": "pinion bearing damping, x", "xi1y": "pinion bearing damping, y",
    "xi1z": "pinion bearing damping, z", "xi2x": "wheel bearing damping, x",
    "xi2y": "wheel bearing damping, y", "xi2z": "wheel bearing damping, z",
    "mu1": "mass ratio m_e/m1 (mesh force on the pinion)",
    "mu2": "mass ratio m_e/m2 (mesh force on the wheel)",
    "xi_p": "mesh damping ratio", "k_m": "mean mesh stiffness",
    "eps": "mesh stiffness variation (k_m[1 + eps cos(omega t + phi)])",
    "phi": "phase of the mesh stiffness variation",
    "e_m": "transmission error amplitude E_m/b_c", "psi1": "phase of the transmission error",
    "f_g": "static mesh load", "f_a": "external load fluctuation amplitude",
    "phi_a": "phase of the external load fluctuation",
    "b": "half backlash (mesh gap)", "b_j": "half bearing clearance (support gap)",
    "omega": "mesh frequency",
}


@dataclass(frozen=True)
class PhysicalData:
    """Physical description of a straight bevel pair; :meth:`dimensionless`
    maps it onto the model's parameters.

    The article gives b_c, T_g, E_m and K_m (its table). Everything else is
    an assumption documented in docs/model.md: a 1:2 straight bevel pair at
    90 deg shaft angle (20 and 40 teeth), 20 deg pressure angle, rolling
    bearings of 5e8 N/m in every direction with 5 % modal damping.
    """

    b_c: float = 1e-4            # characteristic length [m] (article)
    T_g: float = 300.0           # input torque [N m] (article)
    E_m: float = 2e-5            # transmission error amplitude [m] (article)
    K_m: float = 2e9             # mean mesh stiffness [N/m] (article)
    zeta_m: float = 0.08         # mesh damping ratio (article's baseline xi)
    m1: float = 1.5              # pinion mass [kg]
    m2: float = 4.0              # wheel mass [kg]
    I1: float = 1.5e-3           # pinion polar inertia [kg m^2]
    I2: float = 1.6e-2           # wheel polar inertia [kg m^2]
    r1: float = 0.04             # pinion mean pitch radius [m]
    r2: float = 0.08             # wheel mean pitch radius [m]
    K_b1: float = 5e8            # pinion bearing stiffness, every direction [N/m]
    K_b2: float = 5e8            # wheel bearing stiffness, every direction [N/m]
    zeta_b: float = 0.05         # bearing modal damping ratio
    pressure_angle_deg: float = 20.0
    pinion_cone_angle_deg: float = math.degrees(math.atan2(20.0, 40.0))  # 26.565

    def equivalent_mass(self) -> float:
        """m_e of the relative torsional coordinate along the mesh normal:
        1/m_e = r_b1^2/I1 + r_b2^2/I2, with r_bi = r_i cos(alpha)."""
        c = math.cos(math.radians(self.pressure_angle_deg))
        return 1.0 / ((self.r1 * c) ** 2 / self.I1 + (self.r2 * c) ** 2 / self.I2)

    def dimensionless(self) -> dict[str, float]:
        """The dimensionless model parameters (omega excluded).

        Time is scaled by w_n = sqrt(K_m/m_e), lengths by b_c, forces by
        K_m b_c; so k_m = 1, xi_p = zeta_m, e_m = E_m/b_c,
        f_g = T_g/(r_b1 K_m b_c), k_ij = K_bi/(m_i w_n^2),
        mu_i = m_e/m_i, xi_ij = zeta_b sqrt(k_ij) (modal damping of the bearing
        mode).
        """
        alpha = math.radians(self.pressure_angle_deg)
        delta = math.radians(self.pinion_cone_angle_deg)
        m_e = self.equivalent_mass()
        wn2 = self.K_m / m_e
        k1 = self.K_b1 / (self.m1 * wn2)
        k2 = self.K_b2 / (self.m2 * wn2)
        r_b1 = self.r1 * math.cos(alpha)
        out = {
            "a1": math.cos(alpha),
            "a2": math.sin(alpha) * math.cos(delta),
            "a3": math.sin(alpha) * math.sin(delta),
            "mu1": m_e / self.m1,
            "mu2": m_e / self.m2,
            "xi_p": self.zeta_m,
            "k_m": 1.0,
            "e_m": self.E_m / self.b_c,
            "f_g": self.T_g / (r_b1 * self.K_m * self.b_c),
        }
        for axis in "xyz":
            out[f"k1{axis}"] = k1
            out[f"k2{axis}"] = k2
            out[f"xi1{axis}"] = self.zeta_b * math.sqrt(k1)
            out[f"xi2{axis}"] = self.zeta_b * math.sqrt(k2)
        return out


PHYSICAL_FIELDS: tuple[str, ...] = tuple(f.name for f in fields(PhysicalData))

#: Parameters the physical block does not determine, with their defaults.
_NON_PHYSICAL_DEFAULTS: dict[str, float] = {
    "eps": 1.0,      # the article writes k_m[1 + cos(omega t + phi)]
    "phi": 0.0, "psi1": 0.0,
    "f_a": 0.0, "phi_a": 0.0,
    "b": 1.0, "b_j": 1.0,   # article's table
    "omega": 1.0,
}


def parameters(physical: PhysicalData | None = None, **overrides: float) -> dict[str, float]:
    """Every model parameter: derived from ``physical`` (default
    :class:`PhysicalData`), then ``overrides`` on top. Raises KeyError on an
    unknown name."""
    for name in overrides:
        if name not in PARAM_INDEX:
            raise KeyError(f"unknown model parameter {name!r}")
    values = {**(physical or PhysicalData()).dimensionless(), **_NON_PHYSICAL_DEFAULTS, **overrides}
    return {name: float(values[name]) for name in PARAM_NAMES}


DEFAULTS: dict[str, float] = parameters()


def gap(x, b):
    """The backlash / clearance function f(x; b) = x - clip(x, -b, b)."""
    return x - np.clip(x, -b, b)


def mesh_normal_coords(p: dict) -> list:
    """Coefficients c with x_n + e_m cos(...) = c . (x1 y1 z1 x2 y2 z2 th)."""
    return [p["a1"], p["a2"], -p["a3"], -p["a1"], -p["a2"], p["a3"], 1.0]


def static_equilibrium(p: dict) -> np.ndarray:
    """Rest state of the mean system (eps, e_m, f_a set to zero): the mesh
    carries f_g, each bearing the matching share, velocities zero.

    With f_g > 0 the mesh closes on its drive side: f(x_n; b) = f_g/k_m, so
    x_n = b + f_g/k_m. A bearing carrying load L sits at -sign(L)(b_j + |L|/k);
    an unloaded one at 0 (inside its clearance). ``p`` maps names to floats or
    to equal-length arrays (one entry per trajectory); the result has shape
    ``(14,)`` or ``(n, 14)`` accordingly. Stiffnesses that carry load must be
    positive (the spec checks this before we get here).
    """
    q = {name: np.asarray(p[name], dtype=float) for name in PARAM_NAMES}
    shape = np.broadcast_shapes(*(v.shape for v in q.values()))
    load = q["f_g"]

    def offset(force, gap_width, stiffness):
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(force == 0.0, 0.0,
                            np.sign(force) * (gap_width + np.abs(force) / stiffness))

    xn = offset(load, q["b"], q["k_m"])
    # the F term of each translational equation is +/- mu a F; at rest
    # k f(q; b_j) = -(that term), so the bearing sits on the opposite side
    share = {
        "x1": q["mu1"] * q["a1"], "y1": q["mu1"] * q["a2"], "z1": -q["mu1"] * q["a3"],
        "x2": -q["mu2"] * q["a1"], "y2": -q["mu2"] * q["a2"], "z2": q["mu2"] * q["a3"],
    }
    state = np.zeros(shape + (N_STATE,))
    for i, name in enumerate(("x1", "y1", "z1", "x2", "y2", "z2")):
        state[..., i] = -offset(share[name] * load, q["b_j"], q[f"k{name[1]}{name[0]}"])
    coords = mesh_normal_coords(q)
    state[..., 6] = xn - sum(coords[i] * state[..., i] for i in range(6))
    return state


# --- physical units -----------------------------------------------------------

#: Teeth on the pinion of the assumed pair (20 and 40 teeth, docs/model.md):
#: the mesh frequency is this many times the pinion's rotation frequency.
PINION_TEETH = 20


@dataclass(frozen=True)
class Units:
    """The scales that turn the model's dimensionless quantities into
    physical ones, for the reader of a report or an export.

    Time is scaled by the mesh's natural frequency ``omega_n`` = sqrt(K_m/m_e)
    [rad/s], lengths by ``b_c`` [m] and forces by K_m b_c [N]
    (:meth:`PhysicalData.dimensionless`). So a dimensionless mesh frequency
    omega is omega * omega_n rad/s of the mesh, omega * omega_n / 2 pi Hz,
    and the pinion turns at 60 f_mesh / z1 rpm. The dynamic load factor is
    F / f_g: the dynamic mesh force over the static one, in either scale.
    """

    omega_n: float              # [rad/s]
    b_c: float                  # [m]
    force_scale: float          # K_m b_c [N]
    pinion_teeth: int = PINION_TEETH

    def mesh_hz(self, omega):
        """The mesh frequency [Hz] of the dimensionless mesh frequency ``omega``."""
        return np.asarray(omega, float) * self.omega_n / (2.0 * math.pi)

    def rpm(self, omega):
        """The pinion speed [rpm] at the dimensionless mesh frequency ``omega``."""
        return 60.0 * self.mesh_hz(omega) / self.pinion_teeth

    def omega(self, rpm):
        """The dimensionless mesh frequency of a pinion speed ``rpm`` (the inverse of :meth:`rpm`)."""
        return np.asarray(rpm, float) * self.pinion_teeth * 2.0 * math.pi / (60.0 * self.omega_n)

    def micrometres(self, x):
        """A dimensionless displacement (x_n, b, ...) in µm."""
        return np.asarray(x, float) * self.b_c * 1e6

    def newtons(self, force):
        """A dimensionless mesh force (F, f_g, ...) in N."""
        return np.asarray(force, float) * self.force_scale

    @staticmethod
    def load_factor(force, f_g):
        """The dynamic load factor F / F_static (``f_g`` the static mesh load, dimensionless)."""
        return np.asarray(force, float) / np.asarray(f_g, float)


def units(physical: PhysicalData | None = None, pinion_teeth: int = PINION_TEETH) -> Units:
    """The physical scales of ``physical`` (default :class:`PhysicalData`)."""
    p = physical or PhysicalData()
    return Units(omega_n=math.sqrt(p.K_m / p.equivalent_mass()), b_c=p.b_c, force_scale=p.K_m * p.b_c,
                 pinion_teeth=pinion_teeth)
