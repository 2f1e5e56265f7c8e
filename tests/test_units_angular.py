"""Rates without a silent 2 pi (issue 21 item 1): Hz counts cycles, rpm/rad/s/deg/s count angle.

pint takes the radian as dimensionless, so by itself it reads "10 Hz" as 10 rad/s and "600 rpm" as
62.8 Hz. The rule (judder.units): a cycle or a revolution is 2 pi rad; a bare 1/s is Hz as a
frequency and refused as an angular velocity. Checked directly, through the model loader (every
schema field with a rate), through a property file and through a study factor.
"""

from __future__ import annotations

import math
import textwrap

import pytest

from judder.doe.factors import Factor
from judder.errors import ModelError
from judder.model.load import load_model
from judder.model.properties import read_table
from judder.units import to_si

TWO_PI = 2 * math.pi


@pytest.mark.parametrize("text,dimension,si", [
    ("10 Hz", "angular_velocity", TWO_PI * 10),          # pint alone: 10
    ("2 kHz", "angular_velocity", TWO_PI * 2000),
    ("600 rpm", "frequency", 10.0),                      # pint alone: 62.83
    ("600 rpm", "angular_velocity", TWO_PI * 10),
    ("3 rad/s", "frequency", 3 / TWO_PI),
    ("90 deg/s", "angular_velocity", math.pi / 2),
    ("90 deg/s", "frequency", 0.25),
    ("3 cycle/s", "frequency", 3.0),                     # pint's cycle is a turn, 2 pi rad
    ("10 Hz", "frequency", 10.0),
    ("10 1/s", "frequency", 10.0),                       # SI: Hz = 1/s
    ("600 1/min", "frequency", 10.0),
    ("5", "angular_velocity", 5.0),                      # plain numbers are SI
])
def test_rate_rule(text, dimension, si):
    assert to_si(text, dimension) == pytest.approx(si, rel=1e-12)


@pytest.mark.parametrize("text", ["10 1/s", "10 /min", "2 s^-1"])
def test_bare_rate_refused_as_angular_velocity(text):
    with pytest.raises(ModelError) as ei:
        to_si(text, "angular_velocity", field="bodies.wheel.angular_velocity")
    assert ei.value.field == "bodies.wheel.angular_velocity"
    assert "ambiguous" in ei.value.reason and "rad/s" in ei.value.reason


def test_angle_squared_per_time_refused():
    with pytest.raises(ModelError, match="neither an angle nor cycles"):
        to_si("3 rad^2/s", "angular_velocity")


MODEL = """
    name: rates
    bodies:
      wheel:
        mass: 10 kg
        inertia: [1, 1, 1]
        com: [0, 0, 0.3]
        angular_velocity: [0, {wy}, 0]
    inputs:
      shake: {{dimension: length, signal: {{type: sine, amplitude: 1 mm, frequency: {f_sine}}}}}
      sweep: {{dimension: length, signal: {{type: chirp, amplitude: 1 mm, f0: {f0}, f1: 1200 rpm, duration: 1 s}}}}
      spin: {{dimension: angular_velocity, signal: {{type: constant, value: {w_input}}}}}
    elements:
      brake:
        type: disc_brake
        i: ground
        j: wheel
        position: [0, 0, 0.3]
        btv_mode: time
        btv: [{{amplitude: 10 N*m, frequency: {f_btv}}}]
        stick_velocity: {w_stick}
    simulation: {{output_rate: {rate}}}
"""
RATES = dict(wy="10 Hz", f_sine="600 rpm", f0="60 rpm", w_input="0.5 Hz", f_btv="900 rpm",
             w_stick="1 Hz", rate="60000 rpm")


def _write(tmp_path, **kw):
    p = tmp_path / "rates.yaml"
    p.write_text(textwrap.dedent(MODEL.format(**{**RATES, **kw})))
    return p


def test_model_fields_count_cycles_and_angles(tmp_path):
    m = load_model(_write(tmp_path))
    assert m.bodies["wheel"].angular_velocity[1] == pytest.approx(TWO_PI * 10, rel=1e-12)   # 62.83
    assert m.inputs["shake"].signal.frequency == pytest.approx(10.0, rel=1e-12)
    assert m.inputs["sweep"].signal.f0 == pytest.approx(1.0, rel=1e-12)
    assert m.inputs["sweep"].signal.f1 == pytest.approx(20.0, rel=1e-12)
    assert m.elements["brake"].btv[0].frequency == pytest.approx(15.0, rel=1e-12)
    assert m.elements["brake"].stick_velocity == pytest.approx(TWO_PI, rel=1e-12)
    assert m.simulation.output_rate == pytest.approx(1000.0, rel=1e-12)
    # a signal value is converted to its input's dimension when the signals are packed
    from judder.mbs.signals import pack_signals
    _, sp, _ = pack_signals(m.inputs)
    assert sp[2, 0] == pytest.approx(math.pi, rel=1e-12)


def test_model_bare_rate_as_angular_velocity_names_file_line_and_field(tmp_path):
    p = _write(tmp_path, wy="10 1/s")
    with pytest.raises(ModelError) as ei:
        load_model(p)
    e = ei.value
    assert e.file == str(p) and e.line == 8 and "angular_velocity" in e.field
    assert "ambiguous" in e.reason


def test_property_file_frequency_column_in_rpm(tmp_path):
    p = tmp_path / "rig.csv"
    p.write_text("frequency [rpm],stiffness [N/mm],loss_angle [deg]\n600,1000,5\n3000,1200,8\n")
    t = read_table(p, dimensions={"frequency": "frequency", "loss_angle": "angle"})
    assert t["frequency"].tolist() == pytest.approx([10.0, 50.0], rel=1e-12)
    assert t.units["frequency"] == "Hz"
    # without a stated dimension the unit decides, by the same rule: rpm is an angular velocity
    t = read_table(p)
    assert t["frequency"].tolist() == pytest.approx([TWO_PI * 10, TWO_PI * 50], rel=1e-12)
    assert t.units["frequency"] == "rad/s"
    p.write_text("speed [1/s]\n3\n")
    with pytest.raises(ModelError, match="ambiguous") as ei:
        read_table(p, dimensions={"speed": "angular_velocity"})
    assert ei.value.line == 1


def test_dynamic_stiffness_csv_reads_rpm_as_hz(tmp_path):
    from judder.elements.identify import fit_dynamic_stiffness_csv
    k = lambda f: (8e5 + 2400 * 2j * math.pi * f) / (1 + 1.5e-3 * 2j * math.pi * f)   # noqa: E731
    fs = [1.0, 10.0, 20.0, 30.0, 40.0, 50.0]
    rows = [f"{f * 60:.12g},{abs(k(f)) * 1e-3:.12g},{math.degrees(math.atan2(k(f).imag, k(f).real)):.12g}"
            for f in fs]
    p = tmp_path / "k.csv"
    p.write_text("frequency [rpm],stiffness [N/mm],loss_angle [deg]\n" + "\n".join(rows) + "\n")
    r = fit_dynamic_stiffness_csv(p)
    assert r.params["a0"] == pytest.approx(8e5, rel=1e-4)
    assert r.params["b1"] == pytest.approx(1.5e-3, rel=1e-4)


def test_study_factor_rates():
    f = Factor(name="btv_f", paths=["elements.brake.btv.0.frequency"], low="300 rpm", high="900 rpm",
               dimension="frequency")
    assert f.parameters(600.0)["elements.brake.btv.0.frequency"] == pytest.approx(10.0, rel=1e-12)
    w = Factor(name="stick", paths=["elements.brake.stick_velocity"], low="1 Hz", high="3 Hz",
               dimension="angular_velocity")
    assert w.parameters(2.0)["elements.brake.stick_velocity"] == pytest.approx(TWO_PI * 2, rel=1e-12)
    with pytest.raises(ModelError) as ei:
        Factor(name="stick", paths=["elements.brake.stick_velocity"], low="1 1/s", high="3 1/s",
               dimension="angular_velocity")
    assert ei.value.field == "factors.stick.unit" and "ambiguous" in ei.value.reason


def test_study_factor_rate_reaches_the_model(tmp_path):
    f = Factor(name="stick", paths=["elements.brake.stick_velocity"], low="1 Hz", high="3 Hz",
               dimension="angular_velocity")
    m = load_model(_write(tmp_path), overrides=f.parameters(2.0))
    assert m.elements["brake"].stick_velocity == pytest.approx(TWO_PI * 2, rel=1e-12)
