"""YAML with line numbers, loading, model parameters, property files and the model hash."""

import textwrap

import numpy as np
import pytest

from judder.errors import ModelError
from judder.model.examples import example_path
from judder.model.load import load_model, model_from_dict, model_hash
from judder.model.properties import read_table
from judder.model.yamlio import load_yaml_text

BODY = {"mass": "350 kg", "inertia": [120, 100, 150], "com": [0, 0, "0.6 m"]}


def write(tmp_path, text, name="m.yaml"):
    p = tmp_path / name
    p.write_text(textwrap.dedent(text))
    return p


def test_source_map_lines():
    data, smap = load_yaml_text("a:\n  b: 1\n  c:\n    - 1\n    - [2, 3]\n", "f.yaml")
    assert data == {"a": {"b": 1, "c": [1, [2, 3]]}}
    assert smap.get(("a", "b")) == ("f.yaml", 2)
    assert smap.get(("a", "c", 1, 0)) == ("f.yaml", 5)
    assert smap.locate(("a", "c", 7, "x")) == ("f.yaml", 3)  # falls back to the nearest parent


def test_duplicate_key_is_an_error():
    with pytest.raises(ModelError) as ei:
        load_yaml_text("a: 1\nb: 2\na: 3\n", "f.yaml")
    assert ei.value.line == 3 and ei.value.field == "a" and "duplicate" in ei.value.reason


def test_malformed_yaml_line():
    with pytest.raises(ModelError) as ei:
        load_yaml_text("a: 1\nb: [1, 2\nc: 3\n", "f.yaml")
    assert ei.value.line == 3 and ei.value.file == "f.yaml"


def test_example_loads_in_si():
    m = load_model(example_path("quarter_car"))
    assert m.bodies["body"].mass == 350.0 and m.bodies["wheel"].mass == 40.0
    assert m.elements["spring"].stiffness == 25000.0
    assert m.elements["damper"].damping == 1500.0
    assert m.elements["tyre"].stiffness == 200000.0 and m.elements["tyre"].damping == 100.0
    assert m.inputs["road"].dimension == "length"
    assert m.bodies["body"].com == (0.0, 0.0, 0.6)
    # the preload and the tyre free length put the design pose in static equilibrium
    g = 9.80665
    assert m.elements["spring"].preload == pytest.approx(350 * g, rel=1e-9)
    tyre = m.elements["tyre"]
    assert tyre.stiffness * (tyre.free_length - 0.30) == pytest.approx(390 * g, rel=1e-6)


def test_model_parameters_whole_and_text_substitution(tmp_path):
    p = write(tmp_path, """
        parameters: {m: 300 kg, nm: chassis, z: 0.5}
        name: car_${nm}
        bodies:
          b: {mass: "${m}", inertia: [1, 1, 1], com: [0, 0, "${z}"]}
        """)
    m = load_model(p)
    assert m.name == "car_chassis" and m.bodies["b"].mass == 300.0 and m.bodies["b"].com[2] == 0.5
    assert m.parameters["m"] == "300 kg"


def test_unknown_parameter_named_with_line(tmp_path):
    p = write(tmp_path, """
        parameters: {mass: 300 kg}
        bodies:
          b: {mass: "${mas}", inertia: [1, 1, 1], com: [0, 0, 0]}
        """)
    with pytest.raises(ModelError) as ei:
        load_model(p)
    assert ei.value.field == "bodies.b.mass" and ei.value.line == 4
    assert "did you mean 'mass'" in ei.value.reason


def test_model_from_dict_and_hash():
    d = {"bodies": {"b": BODY}}
    a, b = model_from_dict(d), model_from_dict(d)
    assert model_hash(a) == model_hash(b)
    c = model_from_dict(d, {"bodies.b.mass": "351 kg"})
    assert model_hash(c) != model_hash(a)
    assert d["bodies"]["b"]["mass"] == "350 kg"  # the input is not modified


def test_not_a_mapping(tmp_path):
    for text in ["", "- 1\n- 2\n", "just text\n"]:
        with pytest.raises(ModelError) as ei:
            load_model(write(tmp_path, text))
        assert "mapping" in ei.value.reason


def test_missing_model_file(tmp_path):
    with pytest.raises(ModelError) as ei:
        load_model(tmp_path / "nope.yaml")
    assert "not found" in ei.value.reason and "nope.yaml" in ei.value.file


def test_property_file_resolved_relative_to_model(tmp_path):
    (tmp_path / "curves").mkdir()
    csv = tmp_path / "curves" / "damper.csv"
    csv.write_text("# a damper\nvelocity [mm/s], force [kN]\n-100, -0.5\n0, 0\n100, 1.5\n")
    sub = tmp_path / "models"
    sub.mkdir()
    p = write(sub, """
        parameters: {curve: {file: ../curves/damper.csv}}
        bodies: {b: {mass: 1, inertia: [1, 1, 1], com: [0, 0, 0]}}
        """)
    m = load_model(p, allow_outside=True)      # ../curves lies outside the model's folder tree
    assert m.parameters["curve"] == str(csv.resolve())
    t = read_table(m.parameters["curve"])
    assert t.names == ["velocity", "force"]
    np.testing.assert_allclose(t["velocity"], [-0.1, 0.0, 0.1])
    np.testing.assert_allclose(t["force"], [-500.0, 0.0, 1500.0])
    assert t.units == {"velocity": "m/s", "force": "N"}


def test_missing_property_file_names_model_and_field(tmp_path):
    p = write(tmp_path, """
        bodies: {b: {mass: 1, inertia: [1, 1, 1], com: [0, 0, 0]}}
        parameters:
          tyre: {file: tyres/none.tir}
        """)
    with pytest.raises(ModelError) as ei:
        load_model(p)
    e = ei.value
    assert e.file == str(p) and e.field == "parameters.tyre" and e.line == 4 and "none.tir" in e.reason


@pytest.mark.parametrize("text, words", [
    ("a [m], b\n1, x\n", ["not a number", "'b'"]),
    ("a [m], b\n1\n", ["expected 2 values"]),
    ("a [furlongs per blorp], b\n1, 2\n", ["unknown unit"]),
    ("a, a\n1, 2\n", ["distinct"]),
    ("", ["empty"]),
])
def test_bad_tables(tmp_path, text, words):
    p = tmp_path / "t.csv"
    p.write_text(text)
    with pytest.raises(ModelError) as ei:
        read_table(p)
    assert ei.value.file == str(p)
    for w in words:
        assert w in ei.value.reason


def test_table_angles_to_radians(tmp_path):
    p = tmp_path / "t.csv"
    p.write_text("angle [deg],torque [N*m/deg]\n180, 1\n")
    t = read_table(p)
    assert t["angle"][0] == pytest.approx(np.pi) and t.units["angle"] == "rad"
    assert t["torque"][0] == pytest.approx(180 / np.pi) and t.units["torque"] == "N*m/rad"


def test_hash_matches_the_compiler():
    compile_mod = pytest.importorskip("judder.mbs.compile")
    m = load_model(example_path("quarter_car"))
    assert model_hash(m) == compile_mod.model_hash(m)


def test_hash_counts_referenced_files_by_content_not_path(tmp_path):
    # the same model in two folders hashes alike; editing the table it reads changes the hash
    table = "deflection [mm], force [N]\n-2, -300\n0, 0\n2, 300\n"
    text = """
        bodies: {b: {mass: 1, inertia: [1, 1, 1], com: [0, 0, 0]}}
        elements:
          bush: {type: nonlinear_bushing, i: ground, j: b, position: [0, 0, 0],
                 directions: {x: {curve: {file: curve.csv}}}}
    """
    hashes = []
    for sub in ("one", "two"):
        d = tmp_path / sub
        d.mkdir()
        (d / "curve.csv").write_text(table)
        hashes.append(model_hash(load_model(write(d, text))))
    assert hashes[0] == hashes[1]
    (tmp_path / "two" / "curve.csv").write_text(table.replace("300", "310"))
    assert model_hash(load_model(tmp_path / "two" / "m.yaml")) != hashes[0]
