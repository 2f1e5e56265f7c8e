"""Property test: mutated model files never make ``load_model`` raise anything but ModelError."""

import copy
import os
import tempfile
import textwrap

import numpy as np
import pytest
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


# --- property files: .tir and CSV (issue 17) -------------------------------------------------------
TIR_TEXT = (example_path("quarter_car").parent.parent / "tires" / "PacejkaBook_Defaults.tir").read_text(
    encoding="latin-1")
TIR_BITS = ["", "[", "]", "(", ")", "{", "}", "=", "'", '"', "$", "!", "\n", "\r\n", "1e400", "-1D999", "nan",
            "inf", "0", "-0.0", "1e-400", "\x00", "\xff\xfe", "[UNITS]\n", "LENGTH = 'furlong'\n",
            "FITTYP = 62\n", "FNOMIN = 0\n", "{a b}\n1 2\n3\n", " x y z"]

TIR_VALUES = ["1e400", "-1D999", "1e308", "-1e308", "1e-400", "0", "-1", "nan", "inf", "'x'", "'mm'", "abc", "6", "62"]


def _write(data: bytes, suffix: str) -> str:
    fd, name = tempfile.mkstemp(suffix=suffix)
    with os.fdopen(fd, "wb") as fh:
        fh.write(data)
    return name


@settings(max_examples=150, deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(data=st.data())
def test_mutated_tir_files_raise_only_model_error(data):
    from judder.tire.params import load_tir
    text = TIR_TEXT
    if data.draw(st.booleans()):                     # truncated anywhere
        text = text[:data.draw(st.integers(0, len(text)))]
    for _ in range(data.draw(st.integers(0, 4))):
        i = data.draw(st.integers(0, len(text)))
        j = min(len(text), i + data.draw(st.integers(0, 30)))
        text = text[:i] + data.draw(st.sampled_from(TIR_BITS)) + text[j:]
    lines = text.splitlines(keepends=True)
    keyed = [k for k, ln in enumerate(lines) if "=" in ln]
    for _ in range(data.draw(st.integers(0, 3)) if keyed else 0):   # a value replaced, the line kept
        k = data.draw(st.sampled_from(keyed))
        lines[k] = lines[k].split("=")[0] + "= " + data.draw(st.sampled_from(TIR_VALUES)) + "\n"
    text = "".join(lines)
    name = _write(text.encode("latin-1"), ".tir")
    try:
        P = load_tir(name)
    except ModelError as exc:
        assert exc.file == name and exc.reason
    else:   # what is read is finite: no NaN forces from a file that loads (a range limit the file
        # leaves out keeps its open default, +-inf; one written as 1e400 is refused)
        from judder.tire._layout import DEFAULTS
        assert all(np.isfinite(v) or (np.isinf(v) and v == DEFAULTS.get(k)) for k, v in P.values.items())
    finally:
        os.unlink(name)


CSV_UNITS = ["mm", "m", "N", "kN", "s", "deg", "N*m", "furlong", "9**9**9 kg", "", "m/s", "%", "kg!", "1e400 m"]
cells = st.one_of(st.floats(allow_nan=True, allow_infinity=True).map(repr), st.integers(-10**6, 10**6).map(str),
                  st.sampled_from(["", " ", "x", "nan", "-inf", "1e400", "1,2", '"', "#"]), st.text(max_size=6))


@st.composite
def csv_texts(draw):
    ncol = draw(st.integers(0, 3))
    names = draw(st.lists(st.sampled_from(["x", "f", "deflection", "force", "", "x"]), min_size=ncol,
                          max_size=ncol))
    header = ",".join(n + (f" [{u}]" if (u := draw(st.sampled_from(CSV_UNITS))) else "") for n in names)
    rows = draw(st.lists(st.lists(cells, min_size=max(ncol - 1, 0), max_size=ncol + 1), max_size=6))
    text = header + "\n" + "".join(",".join(r) + "\n" for r in rows)
    if draw(st.booleans()):
        i = draw(st.integers(0, len(text)))
        text = text[:i] + draw(st.sampled_from(["\x00", "\n", ",", "[", "]", "#", ""])) + text[i:]
    return text.encode("utf-8") if draw(st.integers(0, 9)) else b"\x89PNG\r\n\x1a\n" + text.encode()


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(data=csv_texts())
def test_csv_property_files_raise_only_model_error(data):
    from judder.elements.bushing_spline import curve_arrays
    from judder.model.properties import read_table
    name = _write(data, ".csv")
    try:
        t = read_table(name)
        assert all(np.all(np.isfinite(c)) for c in t.columns.values())
        x, f = curve_arrays(name, "length", "force", "elements.b.directions.x.curve")
        assert np.all(np.isfinite(x)) and np.all(np.isfinite(f)) and np.all(np.diff(x) > 0) and len(x) >= 2
    except ModelError as exc:
        assert exc.reason
        str(exc)
    finally:
        os.unlink(name)


# --- study files (issue 17) -------------------------------------------------------------------------
STUDY_DIR = example_path("quarter_car").parent.parent / "studies"
STUDY_BITS = ["", ":", "-", "[", "{", "\t", "  ", "'", "&a", "*a", "!!python/object:os.system", "\n", "x: 1\n",
              "1e400", "-1", "nan", "ccd", "maneuver: nowhere\n", "kg", "999999999"]


@settings(max_examples=int(os.environ.get("JUDDER_FUZZ_EXAMPLES", 120)), deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(data=st.data())
def test_mutated_study_files_raise_only_model_or_study_errors(data):
    """A damaged study file is refused with a ModelError or StudyError naming the file, whether the
    damage is in its YAML, its factors, its design or (for a maneuver study) its maneuver and
    responses; nothing is run and no other exception escapes."""
    from judder.doe.study import Study
    from judder.errors import StudyError
    name = data.draw(st.sampled_from(["paper_j_car.yaml", "paper_j_standin.yaml", "paper_j_car_screen.yaml"]))
    text = (STUDY_DIR / name).read_text()
    for _ in range(data.draw(st.integers(1, 3))):
        i = data.draw(st.integers(0, len(text)))
        j = min(len(text), i + data.draw(st.integers(0, 20)))
        text = text[:i] + data.draw(st.sampled_from(STUDY_BITS)) + text[j:]
    d = tempfile.mkdtemp()
    path = os.path.join(d, name)
    try:
        with open(path, "w") as fh:
            fh.write(text)
        try:
            s = Study.from_yaml(path)
            s.build_design()
            if s.spec.maneuver is not None:
                s.evaluator()
        except (ModelError, StudyError) as exc:
            assert str(exc)
    finally:
        import shutil
        shutil.rmtree(d, ignore_errors=True)


def test_a_line_break_in_a_quoted_header_cell_is_a_model_error(tmp_path):
    """Found by the CSV fuzz test: a quoted header cell holding a line break matched no header
    pattern and raised AttributeError."""
    from judder.errors import ModelError
    from judder.model.properties import read_table
    f = tmp_path / "t.csv"
    f.write_bytes(b'\n"\n0.0\n0.0\n')
    with pytest.raises(ModelError, match="header cell 1"):
        read_table(f)
