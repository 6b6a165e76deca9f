import math

import pytest

from reliefsim.errors import InputError
from reliefsim.units import STANDARD_GRAVITY, si_factor, to_si

INCH, LBF = 0.0254, 4.4482216152605


@pytest.mark.parametrize("text,dim,expected", [
    ("750 psi", "pressure", 750 * LBF / INCH**2),
    ("12 bar", "pressure", 12e5),
    ("20 gpm", "flow", 20 * 231 * INCH**3 / 60),           # US gallon = 231 in³
    ("75.7 L/min", "flow", 75.7e-3 / 60),
    ("0.5 mm", "length", 5e-4),
    ("0.239 in", "length", 0.239 * INCH),
    ("0.0006 lbf*s^2/in", "mass", 0.0006 * LBF / INCH),
    ("1030 lbf/in", "stiffness", 1030 * LBF / INCH),
    ("0.3 lbf*s/in", "damping", 0.3 * LBF / INCH),
    ("462 in^3", "volume", 462 * INCH**3),
    ("30 deg", "angle", math.pi / 6),
    ("870 kg/m^3", "density", 870.0),
    ("0.002 in^5/lbf", "compliance", 0.002 * INCH**5 / LBF),
])
def test_parsing_against_hand_conversions(text, dim, expected):
    assert to_si(text, dim) == pytest.approx(expected, rel=1e-12)


def test_weight_density_is_divided_by_standard_gravity():
    gamma = 0.031 * LBF / INCH**3          # N/m³
    assert to_si("0.031 lbf/in^3", "density") == pytest.approx(gamma / STANDARD_GRAVITY, rel=1e-12)
    # and the thesis's sqrt(2g/γ) = 157.89 (with its g = 386.4 in/s²) follows within 0.05 %
    rho_us = 0.031 / 386.4                  # lbf·s²/in⁴
    assert math.sqrt(2 / rho_us) == pytest.approx(157.89, abs=0.01)


@pytest.mark.parametrize("text,dim,fragment", [
    ("1030 lbf", "stiffness", "needs force/length, got force"),
    ("abc", "pressure", "could not parse"),
    ("nan psi", "pressure", "NaN or infinity"),
    ("inf psi", "pressure", "NaN or infinity"),
    ("30", "angle", "with units"),
])
def test_bad_values_name_key_and_expectation(text, dim, fragment):
    with pytest.raises(InputError) as exc:
        to_si(text, dim, "valve.x", "f.toml")
    assert fragment in exc.value.message
    assert exc.value.message.startswith("f.toml: valve.x = ")


def test_bare_number_needs_units():
    with pytest.raises(InputError, match="with units"):
        to_si(750, "pressure", "valve.cracking_pressure")


def test_output_factors():
    assert si_factor("pressure", "us") == pytest.approx(1 / (LBF / INCH**2))
    assert si_factor("flow", "us") == pytest.approx(60 / (231 * INCH**3))


def test_exact_output_factors_agree_with_pint():
    from reliefsim.units import _EXACT_PER_SI, UNIT_SYSTEMS, registry

    ureg = registry()
    for system in ("si", "us", "si_eng"):
        for quantity, (unit, _suffix, _label) in UNIT_SYSTEMS[system].items():
            if unit in _EXACT_PER_SI:
                si = UNIT_SYSTEMS["si"][quantity][0]
                assert _EXACT_PER_SI[unit] == pytest.approx(ureg.Quantity(1.0, si).to(unit).magnitude, rel=1e-12), unit


def test_unit_cache_round_trip(tmp_path, monkeypatch):
    import reliefsim.units as u

    monkeypatch.setenv("RELIEFSIM_CACHE_DIR", str(tmp_path))
    monkeypatch.setattr(u, "_cache", None)
    monkeypatch.setattr(u, "_cache_dirty", False)
    x = u.to_si("123.5 psi", "pressure")
    u._disk_cache_flush()
    monkeypatch.setattr(u, "_cache", None)
    assert u._disk_cache()["pressure|123.5 psi"] == x
    # a bad value is never served from the cache
    with pytest.raises(InputError):
        u.to_si("123.5 lbf", "pressure")
