"""Factors, coding and Gent's relation."""

import math

import numpy as np
import pytest

from judder.doe.factors import Factor, parameters, to_coded, to_natural
from judder.errors import ModelError
from judder.materials import gent_youngs_modulus, hardness_stiffness_factor


def test_gent_reference_is_one_and_monotone():
    assert hardness_stiffness_factor(65.0, 65.0) == 1.0
    s = np.linspace(20, 95, 60)
    f = hardness_stiffness_factor(s, 65.0)
    assert np.all(np.diff(f) > 0)
    # a hand value: S = 50 -> 0.0981*(56+381.168)/(0.137505*127) = 2.4558 MPa
    assert gent_youngs_modulus(50.0) == pytest.approx(0.0981 * 437.168 / (0.137505 * 127.0), rel=1e-12)
    assert gent_youngs_modulus(50.0) == pytest.approx(2.4558, abs=1e-4)


@pytest.mark.parametrize("bad", [0.0, 100.0, -5.0, 120.0, float("nan")])
def test_gent_range(bad):
    with pytest.raises(ModelError, match="Shore A"):
        gent_youngs_modulus(bad)


def test_coding_round_trip_vectorised():
    fs = [Factor("DV1", ["a"], 60, 70), Factor("DV6", ["b"], 1.49, 1.82, centre=1.65)]
    coded = np.array([[-1, -1], [1, 1], [0, 0], [math.sqrt(2), -0.3]])
    nat = to_natural(coded, fs)
    assert np.allclose(nat[0], [60, 1.49]) and np.allclose(nat[1], [70, 1.82])
    assert np.allclose(nat[2], [65, 1.655])
    assert np.allclose(to_coded(nat, fs), coded)


def test_units_and_transforms():
    spring = Factor("DV5", ["front.spring.k"], "2.25 kgf/mm", "2.75 kgf/mm", dimension="stiffness")
    assert spring.unit is not None and spring.low == 2.25
    assert spring.parameters(2.5)["front.spring.k"] == pytest.approx(2.5 * 9.80665e3)
    ang = Factor("DV2", ["front.g_bush.angle"], 20, 40, transform="angle")
    assert ang.parameters(30)["front.g_bush.angle"] == pytest.approx(math.radians(30))
    damper = Factor(
        "DV6",
        ["d.ext", "d.comp"],
        0.9,
        1.1,
        transform="scale",
        base={"d.ext": "1.655 kN*s/m", "d.comp": "0.82 kN*s/m"},
        base_dimension="damping",
    )
    p = damper.parameters(0.9)
    assert p["d.ext"] == pytest.approx(1489.5) and p["d.comp"] == pytest.approx(738.0)
    bush = Factor("DV1", ["g.k"], 60, 70, transform="shore", base="1500 N/mm")
    assert bush.shore_ref == 65
    assert bush.parameters(65)["g.k"] == pytest.approx(1.5e6)
    assert bush.parameters(70)["g.k"] == pytest.approx(1.5e6 * hardness_stiffness_factor(70, 65))
    assert parameters([65, 0.9], [bush, damper]) == {
        "g.k": pytest.approx(1.5e6),
        "d.ext": pytest.approx(1489.5),
        "d.comp": pytest.approx(738.0),
    }


def test_factor_errors():
    with pytest.raises(ModelError, match="high level"):
        Factor("A", ["a"], 70, 60)
    with pytest.raises(ModelError, match="base"):
        Factor("A", ["a"], 60, 70, transform="shore")
    with pytest.raises(ModelError, match="midpoint"):
        Factor("A", ["a"], 60, 70, centre=67)
    with pytest.raises(ModelError, match="stiffness"):
        Factor("A", ["a"], "1 m", "2 m", dimension="stiffness")
    with pytest.raises(ModelError, match="two factors"):
        parameters([0, 0], [Factor("A", ["a"], 0, 1), Factor("B", ["a"], 0, 1)])
