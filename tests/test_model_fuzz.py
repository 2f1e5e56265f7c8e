"""Property test: mutated model files never make ``load_model`` raise anything but ModelError."""

import copy
import os
import tempfile
import textwrap

import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from judder.errors import ModelError
from judder.model.examples import example_path
from judder.model.load import load_model, model_from_dict

QUARTER = yaml.safe_load(example_path("quarter_car").read_text())
RIG = yaml.safe_load(textwrap.dedent("""
    parameters: {k: 26 kN/m}
    bodies:
      chassis: {mass: 700 kg, inertia: [300, 500, 600], com: [0, 0, 0.6 m]}
    elements:
      heave: {type: joint, kind: translational, i: ground, j: chassis, position: [0, 0, 0.6]}
    subsystems:
      left: {template: corner, parameters: {spring_rate: "${k}"}}
      right: {template: corner, parameters: {spring_rate: "${k}"}, mirror: y}
    """))

UNITS = ["kg", "m", "mm", "N/mm", "kgf/mm", "kN*s/m", "deg", "s", "Hz", "furlong", "m/s^2", "%", ""]
scalars = st.one_of(
    st.none(), st.booleans(), st.integers(-10**6, 10**6),
    st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=12),
    st.builds(lambda x, u: f"{x} {u}", st.floats(-1e4, 1e4, allow_nan=False), st.sampled_from(UNITS)),
    st.sampled_from(["${k}", "${nope}", "^chassis", "ground", "body.top_mount", "wheel", "a.b.c",
                     "translational", "marker", "step", "${", "x${k}y"]),
)
values = st.recursive(scalars, lambda inner: st.one_of(
    st.lists(inner, max_size=4), st.dictionaries(st.text(max_size=6), inner, max_size=3),
    st.builds(lambda f: {"file": f}, st.text(max_size=8))), max_leaves=6)


def paths(node, prefix=()):
    out = [prefix]
    if isinstance(node, dict):
        for k, v in node.items():
            out += paths(v, prefix + (k,))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            out += paths(v, prefix + (i,))
    return out


def get(node, path):
    for p in path:
        node = node[p]
    return node


@st.composite
def mutated(draw):
    doc = copy.deepcopy(draw(st.sampled_from([QUARTER, RIG])))
    for _ in range(draw(st.integers(1, 4))):
        ps = [p for p in paths(doc) if p]
        if not ps:
            break
        path = draw(st.sampled_from(ps))
        parent, last = get(doc, path[:-1]), path[-1]
        op = draw(st.sampled_from(["delete", "replace", "add_key", "swap_type"]))
        if op == "delete":
            del parent[last]
        elif op == "replace":
            parent[last] = draw(values)
        elif op == "add_key" and isinstance(parent, dict):
            parent[draw(st.text(min_size=1, max_size=8))] = draw(values)
        elif op == "swap_type":
            v = parent[last]
            parent[last] = ([v] if not isinstance(v, list) else {"x": v}) if draw(st.booleans()) else str(v)
    return doc


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(doc=mutated(), overrides=st.one_of(st.none(), st.dictionaries(
    st.sampled_from(["parameters.k", "parameters.spring_rate", "elements.spring.stiffness",
                     "bodies.body.com.2", "bodies.nope", "subsystems.left.parameters.y", "x..y"]),
    values, max_size=2)))
def test_mutated_dicts_raise_only_model_error(doc, overrides):
    try:
        model_from_dict(doc, overrides, file=str(example_path("quarter_car")))
    except ModelError as exc:
        assert exc.reason  # and it formats
        str(exc)


@settings(max_examples=100, deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(data=st.data())
def test_mutated_text_raises_only_model_error(data):
    text = example_path("quarter_car").read_text()
    for _ in range(data.draw(st.integers(1, 3))):
        i = data.draw(st.integers(0, len(text)))
        j = min(len(text), i + data.draw(st.integers(0, 20)))
        text = text[:i] + data.draw(st.sampled_from(["", ":", "-", "[", "{", "\t", "  ", "'", "&a", "*a",
                                                     "!!python/object:os.system", "\n", "x: 1\n"])) + text[j:]
    fd, name = tempfile.mkstemp(suffix=".yaml")
    try:
        with os.fdopen(fd, "w") as fh:
            fh.write(text)
        try:
            load_model(name)
        except ModelError as exc:
            assert exc.file == name
    finally:
        os.unlink(name)
