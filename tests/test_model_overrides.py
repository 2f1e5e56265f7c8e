"""Overrides by dotted path on the raw model, before and after template expansion."""

import textwrap

import pytest

from judder.errors import ModelError
from judder.model.examples import example_path
from judder.model.load import load_model
from judder.model.overrides import apply_overrides, parse_set, resolve_path

RAW = {"bodies": {"chassis": {"mass": 1, "com": [0, 0, 0.5]}},
       "elements": {"front_spring": {"type": "spring_damper", "stiffness": "25 kN/m"},
                    "left.spring": {"type": "spring_damper", "damping": 1}}}


def test_set_values_and_list_index():
    out = apply_overrides(RAW, {"elements.front_spring.stiffness": "26 N/mm", "bodies.chassis.com.2": 0.6})
    assert out["elements"]["front_spring"]["stiffness"] == "26 N/mm"
    assert out["bodies"]["chassis"]["com"] == [0, 0, 0.6]
    assert RAW["bodies"]["chassis"]["com"] == [0, 0, 0.5]  # a copy is returned


def test_dotted_names():
    out = apply_overrides(RAW, {"elements.left.spring.damping": 5})
    assert out["elements"]["left.spring"]["damping"] == 5
    assert resolve_path(RAW, "elements.left.spring.damping") == ("elements", "left.spring", "damping")


def test_missing_leaf_allowed_when_schema_has_the_field():
    out = apply_overrides(RAW, {"elements.front_spring.free_length": 0.3})
    assert out["elements"]["front_spring"]["free_length"] == 0.3


@pytest.mark.parametrize("path, words", [
    ("elements.front_sprng.stiffness", ["no 'front_sprng' in elements", "did you mean 'front_spring'"]),
    ("elements.front_spring.stifness", ["did you mean 'stiffness'"]),
    ("bodies.chassis.com.3", ["no '3' in bodies.chassis.com"]),
    ("bodies.chassis.com.x", ["no 'x'"]),
    ("bodies.chassis.mass.value", ["is a value"]),
    ("bodys.chassis.mass", ["<top level>", "did you mean 'bodies'"]),
    ("elements..x", ["bad override path"]),
])
def test_bad_paths(path, words):
    with pytest.raises(ModelError) as ei:
        apply_overrides(RAW, {path: 1})
    assert ei.value.field == path
    for w in words:
        assert w in ei.value.reason


def test_parse_set():
    assert parse_set(["a.b=26 N/mm", "c=[1, 2, 3]", "d=0.5", "e=true", "f="]) == {
        "a.b": "26 N/mm", "c": [1, 2, 3], "d": 0.5, "e": True, "f": ""}
    with pytest.raises(ModelError, match="PATH=VALUE"):
        parse_set(["nothing"])
    with pytest.raises(ModelError, match="cannot read"):
        parse_set(["a=[1, 2"])


def test_override_parameter_before_substitution():
    m = load_model(example_path("quarter_car"), {"parameters.spring_rate": "2.5 kgf/mm"})
    assert m.elements["spring"].stiffness == 24516.625
    assert m.parameters["spring_rate"] == "2.5 kgf/mm"


def test_override_after_substitution_wins_over_parameter():
    m = load_model(example_path("quarter_car"), {"parameters.spring_rate": "2.5 kgf/mm",
                                                  "elements.spring.stiffness": "30 kN/m"})
    assert m.elements["spring"].stiffness == 30000.0


def test_unknown_parameter_override():
    with pytest.raises(ModelError) as ei:
        load_model(example_path("quarter_car"), {"parameters.spring_rat": 1})
    assert "did you mean 'spring_rate'" in ei.value.reason


def test_override_subsystem_parameter_and_expanded_member(tmp_path):
    p = tmp_path / "m.yaml"
    p.write_text(textwrap.dedent("""
        bodies:
          chassis: {mass: 700 kg, inertia: [300, 500, 600], com: [0, 0, 0.6 m]}
        subsystems:
          left: {template: corner, parameters: {spring_rate: 20 kN/m}}
        """))
    m = load_model(p, {"subsystems.left.parameters.spring_rate": "22 kN/m",
                       "elements.left.damper.damping": "2 kN*s/m"})
    assert m.elements["left.spring"].stiffness == 22000.0
    assert m.elements["left.damper"].damping == 2000.0


def test_bad_override_value_says_so():
    with pytest.raises(ModelError) as ei:
        load_model(example_path("quarter_car"), {"elements.spring.stiffness": "3 m"})
    assert ei.value.field == "elements.spring.stiffness" and "override" in ei.value.reason
