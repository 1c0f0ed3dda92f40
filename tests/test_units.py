"""The physical units of bevel_taichi.model.units, against a hand calculation
for the default PhysicalData (a 20:40 straight bevel pair, docs/model.md)."""

from __future__ import annotations

import math

import pytest

from bevel_taichi.model import PINION_TEETH, PhysicalData, parameters, units

# By hand, PhysicalData():
#   r_b1 = 0.04 cos 20 deg = 0.0375877 m, r_b1^2 / I1 = 0.00141284 / 0.0015 = 0.941893
#   r_b2 = 0.08 cos 20 deg = 0.0751754 m, r_b2^2 / I2 = 0.00565134 / 0.016  = 0.353209
#   m_e = 1 / 1.295102 = 0.772141 kg
#   omega_n = sqrt(2e9 / 0.772141) = 50 894 rad/s
#   omega = 1: mesh 50 894 / 2 pi = 8 100.0 Hz; pinion 60 * 8 100.0 / 20 = 24 300 rpm
#   F_static = T_g / r_b1 = 300 / 0.0375877 = 7 981.4 N = f_g K_m b_c, f_g = 0.039907
HAND = {"m_e": 0.772141, "omega_n": 50894.0, "hz": 8100.0, "rpm": 24300.0, "F_static": 7981.4}


def test_the_scales_match_the_hand_calculation():
    u = units()
    assert PhysicalData().equivalent_mass() == pytest.approx(HAND["m_e"], rel=1e-5)
    assert u.omega_n == pytest.approx(HAND["omega_n"], rel=1e-5)
    assert float(u.mesh_hz(1.0)) == pytest.approx(HAND["hz"], rel=1e-5)
    assert float(u.rpm(1.0)) == pytest.approx(HAND["rpm"], rel=1e-5)
    assert float(u.micrometres(1.5)) == pytest.approx(150.0)            # b_c = 0.1 mm
    assert float(u.newtons(0.1)) == pytest.approx(20000.0)              # K_m b_c = 2e5 N
    assert float(u.newtons(parameters()["f_g"])) == pytest.approx(HAND["F_static"], rel=1e-4)


def test_speed_is_linear_in_omega_and_inverts():
    u = units()
    assert float(u.rpm(0.5)) == pytest.approx(HAND["rpm"] / 2, rel=1e-5)
    assert float(u.omega(u.rpm(0.647))) == pytest.approx(0.647, rel=1e-12)
    assert PINION_TEETH == 20
    assert float(units(pinion_teeth=40).rpm(1.0)) == pytest.approx(HAND["rpm"] / 2, rel=1e-5)


def test_the_load_factor_is_the_force_over_the_static_load():
    f_g = parameters()["f_g"]
    u = units()
    assert float(u.load_factor(2 * f_g, f_g)) == pytest.approx(2.0)
    # the same in newtons: the ratio does not depend on the scale
    assert float(u.newtons(3 * f_g) / u.newtons(f_g)) == pytest.approx(3.0)


def test_the_physical_block_sets_the_scale():
    # a heavier pinion (and so a larger m_e) lowers omega_n as sqrt(1/m_e)
    p = PhysicalData(I1=3e-3)
    assert units(p).omega_n == pytest.approx(math.sqrt(p.K_m / p.equivalent_mass()))
    assert units(p).omega_n < units().omega_n
