"""Issue 17, classes 6, 7, 12 (rest) and 13: what a model's content can do after ``validate``,
units of property files, implausible magnitudes and divergence, and the trust boundary of property
files. Inputs are built here; the CLI runs in a subprocess (status 2, one line, no traceback)."""

import subprocess
import sys
from importlib import resources

import numpy as np
import pytest
import yaml

from judder.errors import ModelError, SimulationError

TIR = resources.files("judder") / "data" / "tires" / "PacejkaBook_Defaults.tir"
CURVE = "deflection [mm],force [N]\n-2,-2000\n0,0\n2,2000\n"


def judder(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "judder.cli", *map(str, args)], capture_output=True,
                          text=True, timeout=300, cwd=cwd)


def _one_error(r, *words):
    assert r.returncode == 2, (r.returncode, r.stdout[-1000:], r.stderr[-2000:])
    assert "Traceback" not in r.stderr and len(r.stderr.strip().splitlines()) == 1, r.stderr
    for w in words:
        assert w in r.stderr, r.stderr


def _model(folder, curve="curve.csv", tir="tyre.tir", extra_inputs=None, **bw):
    """A wheel on a nonlinear bushing (curve from a CSV file) and a tyre (a .tir file), in ``folder``."""
    direction = {"curve": {"file": curve}} if curve else {}
    direction.update({k: {"file": v} for k, v in bw.items()})
    doc = {
        "name": "content",
        "bodies": {"wheel": {"mass": "20 kg", "inertia": [0.6, 1.0, 0.6], "com": [0, 0, 0.3]}},
        "inputs": dict(extra_inputs or {}),
        "elements": {"mount": {"type": "nonlinear_bushing", "i": "ground", "j": "wheel", "position": [0, 0, 0.3],
                               "stiffness": [1e5, 1e5, 1e5], "rot_stiffness": [1e4, 1e4, 1e4],
                               "directions": {"x": direction}}},
    }
    if tir:
        doc["elements"]["tyre"] = {"type": "tire", "wheel": "wheel", "tir": {"file": tir}, "center": [0, 0, 0.3]}
    p = folder / "model.yaml"
    p.write_text(yaml.safe_dump(doc))
    return p


def _folder(tmp_path, curve_text=CURVE, tir_text=None):
    (tmp_path / "curve.csv").write_text(curve_text)
    (tmp_path / "tyre.tir").write_bytes(TIR.read_bytes() if tir_text is None else tir_text)
    return tmp_path


# --- class 6: validate passes models that fail later --------------------------------------------
def test_validate_reads_property_file_contents(tmp_path):
    good = _model(_folder(tmp_path))
    r = judder("validate", good)
    assert r.returncode == 0, r.stderr
    tir_text = TIR.read_bytes()
    bad_curves = {"binary": b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR", "nan": CURVE.replace("2000\n", "nan\n", 1),
                  "non-monotone": CURVE.replace("\n0,0\n", "\n-3,0\n"), "one-row": "deflection [mm],force [N]\n0,0\n"}
    for text in bad_curves.values():
        (tmp_path / "curve.csv").write_bytes(text if isinstance(text, bytes) else text.encode())
        _one_error(judder("validate", good), "curve.csv")
    (tmp_path / "curve.csv").write_text(CURVE)
    cut = tir_text[:tir_text.index(b"[LATERAL_COEFFICIENTS]")]          # truncated: coefficients missing
    no_units = tir_text.replace(b"[UNITS]", b"[UNITS_GONE]")
    for text in (cut, b"\x00\xff" * 400, no_units):
        (tmp_path / "tyre.tir").write_bytes(text)
        _one_error(judder("validate", good), "tyre.tir")


def test_validate_checks_the_dimension_of_input_signals(tmp_path):
    p = _model(_folder(tmp_path), extra_inputs={"road": {"dimension": "length",
                                                         "signal": {"type": "constant", "value": "10 N"}}})
    _one_error(judder("validate", p), "inputs.road.signal.value", "expected length")


# --- class 7: units -------------------------------------------------------------------------------
def test_csv_columns_in_the_wrong_dimension_are_refused(tmp_path):
    from judder.model.load import load_model
    from judder.model.properties import read_table
    folder = _folder(tmp_path, curve_text=CURVE.replace("deflection [mm]", "deflection [s]"))
    _one_error(judder("validate", _model(folder)), "curve.csv:1", "'deflection' [s]", "expected length")
    (tmp_path / "curve.csv").write_text(CURVE.replace("force [N]", "force [N*m]"))
    _one_error(judder("validate", _model(folder)), "'force' [N*m]", "expected force")
    # a rotational direction wants an angle and a torque: [mm] and [N] are refused there
    (tmp_path / "curve.csv").write_text(CURVE)
    p = _model(folder)
    p.write_text(p.read_text().replace("      x:\n", "      rx:\n"))
    _one_error(judder("validate", p), "expected angle")
    # a parameter row: the Bouc-Wen k of a translational direction is a stiffness
    (tmp_path / "bw.csv").write_text("k [N*m/rad],alpha,A,beta,gamma,n\n1e6,0.6,1,3e4,1.5e4,1.4\n")
    with pytest.raises(ModelError, match=r"'k' \[N\*m/rad\].*expected stiffness"):
        load_model(_model(folder, curve=None, tir=None, bouc_wen="bw.csv"))
    (tmp_path / "dyn.csv").write_text("a0 [N/m],a1 [N*s/m],b0,b1 [Hz]\n0,6800,1,0.013\n")
    with pytest.raises(ModelError, match=r"'b1' \[Hz\].*expected time"):
        load_model(_model(folder, curve=None, tir=None, dynamic="dyn.csv"))
    # the same columns with the right units read exactly as before
    (tmp_path / "dyn.csv").write_text("a0 [N/mm],a1 [N*s/m],b0,b1 [ms]\n1,6800,1,13\n")
    m = load_model(_model(folder, curve=None, tir=None, dynamic="dyn.csv"))
    d = m.elements["mount"].directions["x"].dynamic
    assert (d.a0, d.a1, d.b0, d.b1) == (1000.0, 6800.0, 1.0, 13 * 0.001)
    t = read_table(tmp_path / "curve.csv")
    np.testing.assert_array_equal(t.column("deflection", "length"), t["deflection"])


def test_non_finite_tir_coefficients_name_file_line_and_key(tmp_path):
    from judder.tire.params import load_tir
    text = TIR.read_text(encoding="latin-1")
    lines = text.splitlines(keepends=True)
    n = next(i for i, ln in enumerate(lines) if ln.strip().startswith("PDX1"))
    for value in ("1e400", "-1D999"):
        bad = tmp_path / "big.tir"
        bad.write_text("".join(lines[:n]) + f"PDX1 = {value}\n" + "".join(lines[n + 1:]), encoding="latin-1")
        with pytest.raises(ModelError) as ei:
            load_tir(bad)
        e = ei.value
        assert e.file == str(bad) and e.line == n + 1 and e.field == "PDX1" and "not finite" in e.reason
    # finite in the file, not once scaled to SI: 1e306 km
    big = "".join("LENGTH = 'km'\n" if ln.startswith("LENGTH") else
                  "UNLOADED_RADIUS = 1e306\n" if ln.startswith("UNLOADED_RADIUS") else ln for ln in lines)
    bad.write_text(big, encoding="latin-1")
    with pytest.raises(ModelError, match="UNLOADED_RADIUS is out of range once converted to SI"):
        load_tir(bad)


# --- class 12: implausible magnitudes, divergence, hashing free text -----------------------------
def _body(**kw):
    b = {"mass": 10.0, "inertia": [1, 1, 1], "com": [0, 0, 0]}
    b.update(kw)
    return {"name": "m", "bodies": {"b": b}}


@pytest.mark.parametrize("body, words", [
    ({"mass": 1e-300}, "outside the plausible range 1e-06 kg < mass < 1e+07 kg"),
    ({"mass": "1e8 kg"}, "plausible range"),
    ({"inertia": [1e-20, 1e-20, 1e-20]}, "principal moments"),
    ({"inertia": [1e10, 1e10, 1e10]}, "plausible range"),
    ({"com": [2e6, 0, 0]}, "at most 1e+06 m"),
    ({"velocity": [0, 3e4, 0]}, "at most 10000 m/s"),
])
def test_implausible_bodies_are_refused_at_validation(body, words):
    from judder.model.load import model_from_dict
    with pytest.raises(ModelError) as ei:
        model_from_dict(_body(**body))
    assert words in str(ei.value) and ei.value.field.startswith("bodies.b")


def test_a_run_that_diverges_while_finite_stops_with_time_and_body():
    from judder.model.schema import Model
    from judder.solve.simulate import simulate
    # 1e6 m/s^2 of gravity: every step is exact, nothing turns non-finite; by t = 0.25 s the body is
    # past 1e4 m/s (the old loop ran on to 1e6 m/s and said nothing)
    m = Model.model_validate({"name": "falling", "gravity": [0, 0, -1e6],
                              "bodies": {"rock": {"mass": 1.0, "inertia": [1, 1, 1], "com": [0, 0, 0]}}})
    with pytest.raises(SimulationError) as ei:
        simulate(m, t_end=1.0, step=1e-3, output_rate=100)
    e = ei.value
    assert 0 < e.time <= 0.25 and e.element == "body rock" and "speed" in e.reason
    r = simulate(m.model_copy(update={"gravity": (0.0, 0.0, -9.81)}), t_end=1.0, step=1e-3, output_rate=100)
    assert r.t[-1] == pytest.approx(1.0)


def test_model_hash_of_free_text_and_strings_that_look_like_paths():
    from judder.model.load import model_from_dict, model_hash
    long_path = "/" + "a" * 300                     # too long for the file system: OSError before
    h = model_hash(model_from_dict({**_body(), "description": long_path, "parameters": {"note": long_path}}))
    assert len(h) == 64
    # a description naming a file is free text: the file's content does not enter the hash
    a = model_hash(model_from_dict({**_body(), "description": "/etc/hostname"}))
    assert a == model_hash(model_from_dict({**_body(), "description": "/etc/hostname"}))
    from judder.model.load import canonical_json
    assert '"description": "/etc/hostname"' in canonical_json(model_from_dict({**_body(), "description":
                                                                              "/etc/hostname"}))


# --- class 13: trust boundaries -------------------------------------------------------------------
def test_property_files_and_templates_are_confined_to_the_model_tree(tmp_path):
    from judder.model.load import load_model
    inside = tmp_path / "car"
    inside.mkdir()
    (tmp_path / "outside.csv").write_text(CURVE)
    (inside / "tyre.tir").write_bytes(TIR.read_bytes())
    p = _model(inside, curve="../outside.csv")
    _one_error(judder("validate", p), "model.yaml", "outside.csv", "lies outside the model's folder",
               "--allow-outside")
    assert judder("validate", "--allow-outside", p).returncode == 0
    assert judder("--allow-outside", "validate", p).returncode == 0
    assert load_model(p, allow_outside=True).elements["mount"].directions["x"].curve == str(tmp_path / "outside.csv")
    # an absolute path, a plain path string and a template, all outside
    p = _model(inside, curve=str(tmp_path / "outside.csv"))
    with pytest.raises(ModelError, match="lies outside"):
        load_model(p)
    d = yaml.safe_load(p.read_text())
    d["elements"]["mount"]["directions"]["x"]["curve"] = str(tmp_path / "outside.csv")   # no {file: }
    p.write_text(yaml.safe_dump(d))
    with pytest.raises(ModelError) as ei:
        load_model(p)
    assert "lies outside" in ei.value.reason and ei.value.field == "elements.mount.directions.x.curve"
    (tmp_path / "corner.yaml").write_text((resources.files("judder") / "data" / "templates" / "corner.yaml")
                                          .read_text())
    (inside / "sub.yaml").write_text("bodies: {chassis: {mass: 700, inertia: [300, 500, 600], com: [0, 0, 0.6]}}\n"
                                     "subsystems:\n  fl: {template: ../corner.yaml, parameters: {spring_rate: 1}}\n")
    with pytest.raises(ModelError) as ei:
        load_model(inside / "sub.yaml")
    assert "template" in ei.value.reason and "lies outside" in ei.value.reason and ei.value.line == 3
    # the shipped data folder is always readable (the shipped car's tyres sit beside its folder)
    (inside / "shipped.yaml").write_text(
        "bodies: {chassis: {mass: 700, inertia: [300, 500, 600], com: [0, 0, 0.6]}}\n"
        "subsystems:\n  fl: {template: corner, parameters: {spring_rate: 25 kN/m}}\n")
    assert "fl.wheel" in load_model(inside / "shipped.yaml").bodies


def test_errors_quote_no_file_content(tmp_path):
    from judder.model.properties import read_table
    from judder.tire.tir import read_tir_file
    secret = "hunter2-s3cr3t"
    cases = [f"x [m],f [N]\n1,{secret}\n", f"x [m],f [N]\n{secret}\n", f"x [{secret}!],f\n1,2\n",
             f"{secret}: 1, 2\n1\n", f"root:x:0:0:{secret}:/root:/bin/bash\n"]
    for text in cases:
        (tmp_path / "t.csv").write_text(text)
        try:
            read_table(tmp_path / "t.csv")["x"]
        except ModelError as exc:
            assert secret not in str(exc), str(exc)
        else:
            raise AssertionError(f"accepted {text!r}")
    from judder.tire.params import build_parameters
    lines = TIR.read_text(encoding="latin-1").splitlines(keepends=True)
    for start, bad in (("PDX1", f"{secret} {secret}"), ("PDX1", f"PDX1 = {secret} x"), ("PDX1", f"[{secret}!]"),
                       ("PDX1", f"PDX1 = '{secret}"), ("PDX1", f"PDX1 = '{secret}'"), ("FITTYP", f"FITTYP = {secret}"),
                       ("LENGTH", f"LENGTH = {secret}"), ("LENGTH", f"LENGTH = '{secret}'"),
                       ("LENGTH", f"LENGTH = '{secret}!?'")):
        (tmp_path / "t.tir").write_text("".join(bad + "\n" if ln.startswith(start) else ln for ln in lines),
                                        encoding="latin-1")
        with pytest.raises(ModelError) as ei:
            build_parameters(read_tir_file(tmp_path / "t.tir"))
        assert ei.value.line is not None, str(ei.value)
        if start != "LENGTH" or "!" in bad:     # a plain unit name may be quoted back (docs/limits.md)
            assert secret not in str(ei.value), str(ei.value)


def test_pint_cache_of_pickles_can_be_turned_off():
    import os
    code = "from judder.units import registry; print(getattr(registry(), '_diskcache', None) is None)"
    env = dict(os.environ, JUDDER_PINT_CACHE="0")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=60)
    assert r.stdout.strip() == "True", r.stderr
