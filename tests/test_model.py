"""The glossary and the physical -> dimensionless mapping."""

from __future__ import annotations

import math

import numpy as np
import pytest
import reference as ref

from bevel_taichi import model


def test_every_parameter_has_default_symbol_and_description():
    assert set(model.DEFAULTS) == set(model.PARAM_NAMES)
    assert all(math.isfinite(v) for v in model.DEFAULTS.values())
    assert set(model.PARAM_NAMES) <= set(model.SYMBOLS)
    assert set(model.PARAM_NAMES) <= set(model.DESCRIPTIONS)


def test_article_values_are_the_defaults():
    d = model.DEFAULTS
    assert (d["b"], d["b_j"], d["xi_p"], d["k_m"], d["eps"]) == (1.0, 1.0, 0.08, 1.0, 1.0)
    assert d["e_m"] == pytest.approx(2e-5 / 1e-4)


def test_direction_cosines_are_a_unit_vector_for_20_degrees():
    d = model.DEFAULTS
    assert d["a1"] ** 2 + d["a2"] ** 2 + d["a3"] ** 2 == pytest.approx(1.0)
    assert d["a1"] == pytest.approx(math.cos(math.radians(20)))


def test_physical_scaling():
    base = model.PhysicalData()
    p = base.dimensionless()
    doubled = model.PhysicalData(T_g=600.0).dimensionless()
    assert doubled["f_g"] == pytest.approx(2 * p["f_g"])
    stiff = model.PhysicalData(K_b1=2 * base.K_b1).dimensionless()
    assert stiff["k1x"] == pytest.approx(2 * p["k1x"]) and stiff["k2x"] == p["k2x"]
    # a stiffer mesh raises w_n: bearing stiffness relative to it falls
    assert model.PhysicalData(K_m=4e9).dimensionless()["k1x"] == pytest.approx(p["k1x"] / 2)
    assert p["mu1"] == pytest.approx(base.equivalent_mass() / base.m1)


def test_overrides_and_unknown_names():
    assert model.parameters(xi_p=1.2)["xi_p"] == 1.2
    with pytest.raises(KeyError):
        model.parameters(xi_pp=1.0)


@pytest.mark.parametrize("f_g", [0.04, -0.04, 0.0])
def test_static_equilibrium_is_a_rest_point_of_the_mean_system(f_g):
    p = dict(model.DEFAULTS, f_g=f_g, eps=0.0, e_m=0.0, f_a=0.0)
    s = model.static_equilibrium(p)
    np.testing.assert_allclose(ref.model_rhs(0.0, s, p), 0.0, atol=1e-14)


def test_static_equilibrium_vectorised_matches_scalar():
    cols = {k: np.full(3, v) for k, v in model.DEFAULTS.items()}
    cols["f_g"] = np.array([0.01, 0.04, 0.1])
    states = model.static_equilibrium(cols)
    for i, f in enumerate(cols["f_g"]):
        np.testing.assert_allclose(states[i], model.static_equilibrium(dict(model.DEFAULTS, f_g=f)))
