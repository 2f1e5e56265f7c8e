"""judder.measurement.load: measured files in each format through a channel map (sign, unit,
orientation, resampling with an anti-alias filter) become SI Results with their provenance."""

import numpy as np
import pytest

from judder.errors import ModelError
from judder.measurement import load_channel_map, load_measurement
from judder.results import Result

G0 = 9.80665
MAP = """\
rate: 1000 Hz
channels:
  Spd: {judder: body.vel_x, unit: km/h}
  AccY: {judder: tie.acc_lat, unit: g, sign: -1}
  Ang: {judder: wheel.theta, unit: deg}
triaxial:
  sw:
    channels: [SX, SY, SZ]
    unit: m/s^2
    angles: {z: 30 deg}
    judder: [sw.acc_x, sw.acc_lat, null]
"""


def _rz(deg):
    a = np.radians(deg)
    return np.array([[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1]])


def _truth(t):
    return {"body.vel_x": 50 - 2.0 * t, "tie.acc_lat": 3.0 * np.sin(2 * np.pi * 7 * t),
            "wheel.theta": 160.0 * t, "sw.acc_x": np.cos(2 * np.pi * 5 * t),
            "sw.acc_lat": 0.5 * np.sin(2 * np.pi * 11 * t),
            "sw.acc_z": 0.2 * np.sin(2 * np.pi * 3 * t)}


def _measured_file(path, rate=1000.0, n=2000):
    """The truth as a logger stores it: km/h, g with the sensor reversed, a wrapped encoder in deg,
    a triaxial sensor turned by 30 deg about z."""
    t = np.arange(n) / rate
    tr = _truth(t)
    sensor = _rz(30).T @ np.vstack([tr["sw.acc_x"], tr["sw.acc_lat"], tr["sw.acc_z"]])
    ch = {"Spd": tr["body.vel_x"] * 3.6, "AccY": -tr["tie.acc_lat"] / G0,
          "Ang": np.mod(np.degrees(tr["wheel.theta"]), 360), "SX": sensor[0], "SY": sensor[1], "SZ": sensor[2]}
    units = {"Spd": "km/h", "AccY": "g", "Ang": "deg", "SX": "m/s^2", "SY": "m/s^2", "SZ": "m/s^2"}
    Result(t, ch, units, {"label": "SYNTHETIC test file"}).write(path)
    return t, tr


@pytest.mark.parametrize("ext", ["mf4", "csv", "mat"])
def test_round_trip_with_the_map_applied(tmp_path, ext):
    f = tmp_path / f"run.{ext}"
    t, tr = _measured_file(f)
    (tmp_path / "map.yaml").write_text(MAP)
    m = load_measurement(f, tmp_path / "map.yaml")
    assert np.allclose(m.t, t, atol=1e-12)
    assert m.units == {"body.vel_x": "m/s", "tie.acc_lat": "m/s^2", "wheel.theta": "rad", "sw.acc_x": "m/s^2",
                       "sw.acc_lat": "m/s^2"}
    for n in m.names:   # km/h -> m/s, g -> m/s^2 and the sign, deg -> rad unwrapped, the rotation undone
        assert np.allclose(m[n], tr[n], rtol=0, atol=1e-9 * max(1.0, np.abs(tr[n]).max())), n
    md = m.metadata["measurement"]
    assert md["format"] == {"mf4": "mdf4"}.get(ext, ext) and len(md["sha256"]) == 64
    assert md["synthetic"] is True and md["map"]["file"].endswith("map.yaml")
    assert any(s.get("unwrapped") for s in md["applied"])


def test_map_unit_overrides_the_file_and_g_is_gravity(tmp_path):
    t = np.arange(100) / 100.0
    Result(t, {"a": np.ones_like(t)}, {"a": "m/s^2"}).to_csv(tmp_path / "r.csv")
    (tmp_path / "m.yaml").write_text("channels: {a: {judder: x.acc, unit: g}}\n")
    m = load_measurement(tmp_path / "r.csv", tmp_path / "m.yaml")
    assert np.allclose(m["x.acc"], G0)
    assert "the map's unit is used" in next(s["note"] for s in m.metadata["measurement"]["applied"] if "note" in s)


def test_going_down_in_rate_filters_instead_of_aliasing(tmp_path):
    """2048 Hz -> 1000 Hz: a 900 Hz tone (above the new Nyquist) would alias to 100 Hz with plain
    interpolation; resample_poly's anti-alias filter removes it and keeps a 50 Hz tone's amplitude."""
    fs = 2048.0
    t = np.arange(int(4 * fs)) / fs
    x = np.sin(2 * np.pi * 50 * t) + np.sin(2 * np.pi * 900 * t)
    Result(t, {"x": x}, {"x": "m"}).to_mdf(tmp_path / "r.mf4")
    (tmp_path / "m.yaml").write_text("rate: 1000 Hz\nchannels: {x: y.pos}\n")
    m = load_measurement(tmp_path / "r.mf4", tmp_path / "m.yaml")
    assert np.allclose(np.diff(m.t), 1e-3)
    y = m["y.pos"][200:-200]
    spec = np.abs(np.fft.rfft(y * np.hanning(y.size))) / (np.hanning(y.size).sum() / 2)
    f = np.fft.rfftfreq(y.size, 1e-3)
    assert spec[np.argmin(abs(f - 50))] == pytest.approx(1.0, rel=0.01)
    assert spec[np.argmin(abs(f - 100))] < 0.01          # no alias of the 900 Hz tone
    step = next(s for s in m.metadata["measurement"]["applied"] if "resample" in s)
    assert "resample_poly up 125 down 256" in step["resample"]


def test_decimate_needs_an_integer_ratio(tmp_path):
    t = np.arange(3000) / 1500.0
    Result(t, {"x": np.sin(t)}).to_csv(tmp_path / "r.csv")
    (tmp_path / "m.yaml").write_text("rate: 1000 Hz\nmethod: decimate\nchannels: {x: y}\n")
    with pytest.raises(ModelError, match="integer rate ratio") as e:
        load_measurement(tmp_path / "r.csv", tmp_path / "m.yaml")
    assert e.value.field == "method" and e.value.file.endswith("m.yaml")


@pytest.mark.parametrize("text, line, field, words", [
    ("channels:\n  a: {judder: x, sing: -1}\n", 2, "channels.a.sing", "unknown field 'sing'"),
    ("channels:\n  a: {judder: x, sign: 2}\n", 2, "channels.a.sign", "1 or -1"),
    ("rate: 3 m\n", 1, "rate", "expected frequency"),
    ("triaxial:\n  s:\n    channels: [a, b, c]\n    judder: [x, y, z]\n    matrix: [[1, 0, 0], [0, 2, 0], [0, 0, 1]]\n",
     2, "triaxial.s", "not a rotation"),
    ("channels:\n  a: x\n  b: x\n", 3, "channels.b", "already mapped"),
])
def test_bad_maps_are_refused_with_file_line_and_field(tmp_path, text, line, field, words):
    p = tmp_path / "bad.yaml"
    p.write_text(text)
    with pytest.raises(ModelError) as e:
        load_channel_map(p)
    assert words in e.value.reason and e.value.file == str(p)
    if field:
        assert e.value.field == field and e.value.line == line
    assert "\n" not in str(e.value)


def test_a_mapped_channel_missing_from_the_file_names_the_map_line(tmp_path):
    t = np.arange(10) / 10.0
    Result(t, {"speed": t}).to_csv(tmp_path / "r.csv")
    (tmp_path / "m.yaml").write_text("# map\nchannels:\n  sped: body.vel_x\n")
    with pytest.raises(ModelError, match="no channel 'sped'.*did you mean 'speed'") as e:
        load_measurement(tmp_path / "r.csv", tmp_path / "m.yaml")
    assert e.value.line == 3 and e.value.field == "channels.sped"
