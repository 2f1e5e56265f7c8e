"""Quantities with units in model files: exact conversion to SI, wrong dimensions named."""

import math

import pytest

from judder.errors import ModelError
from judder.model.load import model_from_dict
from judder.units import to_si


@pytest.mark.parametrize("text, dim, expected", [
    ("1 kgf*m", "torque", 9.80665),
    ("2.5 kgf/mm", "stiffness", 24516.625),
    ("30 deg", "angle", math.pi / 6),
    ("1.65 kN*s/m", "damping", 1650.0),
    (0.35, "length", 0.35),
    ("0.35", "length", 0.35),
])
def test_exact_si(text, dim, expected):
    assert to_si(text, dim) == expected


@pytest.mark.parametrize("text, dim, expected", [
    ("350 mm", "length", 0.35), ("100 km/h", "velocity", 100 / 3.6), ("1 kHz", "frequency", 1000.0),
    ("10 ms", "time", 0.01)])
def test_si_to_rounding(text, dim, expected):
    assert to_si(text, dim) == pytest.approx(expected, rel=1e-15, abs=0)


def test_wrong_dimension_names_field_and_both_dimensions():
    with pytest.raises(ModelError) as ei:
        to_si("25 kN", "stiffness", field="elements.spring.stiffness")
    e = ei.value
    assert e.field == "elements.spring.stiffness"
    assert "stiffness" in e.reason and "[mass] / [time] ** 2" in e.reason  # expected
    assert "got [mass] * [length] / [time] ** 2" in e.reason               # got (a force)


def test_wrong_dimension_in_model_names_field_and_dimensions():
    d = {"bodies": {"b": {"mass": "3 m", "inertia": [1, 1, 1], "com": [0, 0, 0]}}}
    with pytest.raises(ModelError) as ei:
        model_from_dict(d, file="m.yaml")
    assert ei.value.field == "bodies.b.mass"
    assert "[mass]" in ei.value.reason and "[length]" in ei.value.reason


@pytest.mark.parametrize("bad", ["3 parsecs/fortnight^", "kg kg kg (", True, [1, 2]])
def test_unreadable_quantities_are_model_errors(bad):
    with pytest.raises(ModelError):
        to_si(bad, "mass")


def test_repeated_strings_convert_alike_and_each_error_names_its_own_field():
    # strings are converted once a process (a cache): the same text in another dimension is another
    # conversion, and an error is raised again, with this call's file and field, not the first one's
    assert to_si("2 kgf", "force") == 2 * 9.80665 and to_si("2 kgf", "force") == 2 * 9.80665
    assert to_si("1500 mm", "length") == 1.5
    with pytest.raises(ModelError):
        to_si("1500 mm", "mass")
    for field, file in (("a.mass", "one.yaml"), ("b.mass", "two.yaml")):
        with pytest.raises(ModelError) as ei:
            to_si("1500 mm", "mass", field=field, file=file)
        assert (ei.value.field, ei.value.file) == (field, file)
