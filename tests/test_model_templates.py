"""Subsystems from templates: parameters, renaming, ^ references, connect, mirroring."""

import textwrap

import numpy as np
import pytest

from judder.errors import ModelError
from judder.mbs.rotations import frame_from_axes, rpy_matrix
from judder.model.load import expand_model, load_model
from judder.model.mirror import frame as mirror_frame

S = np.diag([1.0, -1.0, 1.0])

TEMPLATE = """
parameters:
  y: 0.7 m
  k: 20 kN/m
  label: arm
  rpy: [10 deg, 20 deg, 30 deg]
bodies:
  arm:
    mass: 5 kg
    inertia: [0.2, 0.25, 0.3, 0.01, 0.02, 0.03]
    com: [0.1, "${y}", 0.2]
    orientation: {rpy: "${rpy}"}
    angular_velocity: [1, 2, 3]
    markers:
      outer: {position: [0.1, 0.9 m, 0.2], orientation: {z_axis: [0, 1, 1], x_axis: [1, 0, 0]}}
elements:
  pivot:
    type: bushing
    i: ^chassis
    j: arm
    position: [0, "${y}", 0.2]
    stiffness: [1e6, 1e6, 1e6]
    preload: [0, 10, 0]
    preload_torque: [1, 2, 3]
  spring:
    type: spring_damper
    i: ^chassis
    j: arm
    point_i: ^chassis.mount
    point_j: arm.outer
    stiffness: "${k}"
  push:
    type: force
    body: arm
    point: arm.outer
    direction: [0, 1, 0]
  twist:
    type: torque
    body: arm
    direction: [1, 1, 1]
sensors:
  arm_acc: {type: marker, body: arm, point: arm.outer, directions: {lat: [0, 1, 0]}}
  spring_out: {type: element, element: spring}
  ${label}_state: {type: body, body: arm}
"""

MODEL = """
bodies:
  chassis:
    mass: 500 kg
    inertia: [100, 200, 250]
    com: [0, 0, 0.5]
    markers: {mount: {position: [0, 0.5, 0.6]}}
subsystems:
  left: {template: arm.yaml, parameters: {k: 25 kN/m}}
  right: {template: arm.yaml, mirror: y}
"""


@pytest.fixture
def files(tmp_path):
    (tmp_path / "arm.yaml").write_text(textwrap.dedent(TEMPLATE))
    p = tmp_path / "m.yaml"
    p.write_text(textwrap.dedent(MODEL))
    return tmp_path, p


def test_names_prefixed_and_references_rewritten(files):
    _, p = files
    m = load_model(p)
    assert set(m.bodies) == {"chassis", "left.arm", "right.arm"}
    assert {"left.pivot", "left.spring", "right.push"} <= set(m.elements)
    assert "left.arm_state" in m.sensors  # a text-substituted name
    e = m.elements["left.pivot"]
    assert (e.i, e.j) == ("chassis", "left.arm")
    s = m.elements["left.spring"]
    assert s.point_j == "left.arm.outer" and s.point_i == "chassis.mount"
    assert m.sensors["left.spring_out"].element == "left.spring"
    assert m.elements["left.spring"].stiffness == 25000.0   # given parameter
    assert m.elements["right.spring"].stiffness == 20000.0  # default


def test_mirrored_points_vectors_tensors(files):
    _, p = files
    m = load_model(p)
    L, R = m.bodies["left.arm"], m.bodies["right.arm"]
    assert L.com == (0.1, 0.7, 0.2) and R.com == (0.1, -0.7, 0.2)
    assert R.markers["outer"].position == (0.1, -0.9, 0.2)
    np.testing.assert_allclose(R.inertia_matrix(), S @ L.inertia_matrix() @ S)
    assert R.angular_velocity == (-1.0, 2.0, -3.0)  # axial vector: -S w
    pl, pr = m.elements["left.pivot"], m.elements["right.pivot"]
    assert pr.position == (0.0, -0.7, 0.2)
    assert pr.preload == (0.0, -10.0, 0.0) and pr.preload_torque == (-1.0, 2.0, -3.0)
    assert m.elements["right.push"].direction == (0.0, -1.0, 0.0)      # a force: polar
    assert m.elements["right.twist"].direction == (-1.0, 1.0, -1.0)    # a torque: axial
    assert m.sensors["right.arm_acc"].directions["lat"] == (0.0, -1.0, 0.0)
    assert pl.position == (0.0, 0.7, 0.2)


@pytest.mark.parametrize("frame", [{"rpy": [0.3, -0.4, 1.2]}, {"rpy": ["10 deg", "20 deg", "30 deg"]},
                                   {"z_axis": [0.2, 0.9, 0.3], "x_axis": [1, 0.1, 0]}])
def test_mirrored_frame_is_proper_rotation_S_R_S(frame):
    from judder.model.schema import Orientation
    R = Orientation.model_validate(frame).matrix()
    Rm = Orientation.model_validate(mirror_frame(frame)).matrix()
    np.testing.assert_allclose(Rm, S @ R @ S, atol=1e-12)
    assert np.linalg.det(Rm) == pytest.approx(1.0)
    np.testing.assert_allclose(Rm.T @ Rm, np.eye(3), atol=1e-12)


def test_mirrored_body_frame_in_model(files):
    _, p = files
    m = load_model(p)
    RL = m.bodies["left.arm"].orientation.matrix()
    RR = m.bodies["right.arm"].orientation.matrix()
    np.testing.assert_allclose(RL, rpy_matrix(*np.radians([10, 20, 30])), atol=1e-12)
    np.testing.assert_allclose(RR, S @ RL @ S, atol=1e-12)
    ML = m.bodies["left.arm"].markers["outer"].orientation.matrix()
    MR = m.bodies["right.arm"].markers["outer"].orientation.matrix()
    np.testing.assert_allclose(MR, S @ ML @ S, atol=1e-12)
    np.testing.assert_allclose(ML, frame_from_axes([0, 1, 1], [1, 0, 0]), atol=1e-12)


def test_connect_maps_outside_names(tmp_path, files):
    d, _ = files
    p = d / "c.yaml"
    p.write_text(textwrap.dedent("""
        bodies:
          frame: {mass: 500 kg, inertia: [100, 200, 250], com: [0, 0, 0.5],
                  markers: {mount: {position: [0, 0.5, 0.6]}}}
        subsystems:
          left: {template: arm, connect: {chassis: frame}}
        """))
    m = load_model(p)
    assert m.elements["left.pivot"].i == "frame" and m.elements["left.spring"].point_i == "frame.mount"


def test_unknown_local_reference_is_error(files):
    d, p = files
    (d / "arm.yaml").write_text(textwrap.dedent(TEMPLATE).replace("i: ^chassis\n", "i: chassis\n"))
    with pytest.raises(ModelError) as ei:
        load_model(p)
    e = ei.value
    assert e.file.endswith("arm.yaml") and e.field == "elements.pivot.i" and "^chassis" in e.reason


def test_bad_template_parameter_and_missing_template(files):
    d, p = files
    p.write_text(textwrap.dedent(MODEL).replace("{k: 25 kN/m}", "{kk: 25 kN/m}"))
    with pytest.raises(ModelError) as ei:
        load_model(p)
    assert ei.value.field == "subsystems.left.parameters.kk" and "did you mean 'k'" in ei.value.reason
    p.write_text(textwrap.dedent(MODEL).replace("arm.yaml, parameters", "leg.yaml, parameters"))
    with pytest.raises(ModelError) as ei:
        load_model(p)
    assert ei.value.field == "subsystems.left.template" and ei.value.file == str(p)


def test_wrong_unit_in_parameter_points_at_the_value(files):
    d, p = files
    p.write_text(textwrap.dedent(MODEL).replace("{k: 25 kN/m}", "{k: 25 kN}"))
    with pytest.raises(ModelError) as ei:
        load_model(p)
    e = ei.value
    assert e.file == str(p) and e.line == 9 and e.field == "elements.left.spring.stiffness"


def test_name_clash_and_self_include(files):
    d, p = files
    p.write_text(textwrap.dedent(MODEL) + "elements:\n  left.pivot: {type: force, body: chassis, "
                 "point: [0, 0, 0], direction: [0, 0, 1]}\n")
    with pytest.raises(ModelError, match="left.pivot"):
        load_model(p)
    (d / "loop.yaml").write_text("subsystems: {again: {template: loop.yaml}}\n")
    p.write_text("bodies: {b: {mass: 1, inertia: [1, 1, 1], com: [0, 0, 0]}}\n"
                 "subsystems: {x: {template: loop.yaml}}\n")
    with pytest.raises(ModelError, match="includes itself"):
        load_model(p)


def test_shipped_corner_template_mirrored(tmp_path):
    p = tmp_path / "rig.yaml"
    p.write_text(textwrap.dedent("""
        parameters: {k: 26 kN/m}
        bodies:
          chassis: {mass: 700 kg, inertia: [300, 500, 600], com: [0, 0, 0.6 m]}
        elements:
          heave: {type: joint, kind: translational, i: ground, j: chassis, position: [0, 0, 0.6]}
        subsystems:
          left: {template: corner, parameters: {spring_rate: "${k}"}}
          right: {template: corner, parameters: {spring_rate: "${k}"}, mirror: y}
        """))
    m = load_model(p)
    assert m.bodies["right.wheel"].com == (0.0, -0.75, 0.3)
    assert m.elements["right.spring"].stiffness == 26000.0
    assert m.elements["right.tyre"].input == "right.road" and "right.road" in m.inputs
    raw = expand_model(p)
    assert "subsystems" not in raw and raw["elements"]["left.guide"]["i"] == "chassis"
