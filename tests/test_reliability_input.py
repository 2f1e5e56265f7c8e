"""Issue 17, classes 1, 2 and 9: small inputs that ask for unbounded work, usage errors, option
ranges. Each runs the CLI (or the loader) in a subprocess with a time bound: the old code hangs or
prints a traceback."""

import subprocess
import sys
from importlib import resources

import pytest
import yaml

QC = str(resources.files("judder") / "data" / "models" / "quarter_car.yaml")
EXAMPLE = resources.files("judder") / "data" / "studies" / "paper_j_standin.yaml"


def judder(*args, timeout=120, cwd=None):
    return subprocess.run([sys.executable, "-m", "judder.cli", *map(str, args)], capture_output=True, text=True,
                          timeout=timeout, cwd=cwd)


def python(code: str, timeout=60):
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=timeout)


def _one_error(r, *words):
    assert r.returncode == 2, (r.returncode, r.stderr[-2000:])
    assert "Traceback" not in r.stderr and len(r.stderr.strip().splitlines()) <= 2, r.stderr
    for w in words:
        assert w in r.stderr, r.stderr


def _laughs(levels=9) -> str:
    lines = ["a0: &a0 [lol, lol, lol, lol, lol, lol, lol, lol, lol]"]
    for i in range(1, levels + 1):
        lines.append(f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * 9) + "]")
    return "\n".join(lines) + "\n"


# --- class 1: unbounded work --------------------------------------------------------------------
def test_yaml_alias_bomb_in_a_model_is_refused_quickly(tmp_path):
    bomb = tmp_path / "bomb.yaml"
    bomb.write_text("name: bomb\n" + _laughs())
    r = judder("validate", bomb, timeout=60)
    _one_error(r, f"{bomb}:2", "aliases expand to more than 100000")


def test_yaml_alias_bomb_in_a_study_is_refused(tmp_path):
    bomb = tmp_path / "study.yaml"
    bomb.write_text(EXAMPLE.read_text() + "\n" + _laughs().replace("a0:", "x0:", 1).replace("&a0", "&x0")
                    .replace("*a0", "*x0"))
    r = python(f"from judder.doe.study import load_spec; load_spec({str(bomb)!r})")
    assert r.returncode == 1 and "ModelError" in r.stderr and "aliases expand" in r.stderr, r.stderr[-500:]


def test_aliases_within_the_bound_still_work(tmp_path):
    from judder.model.yamlio import load_yaml_text
    data, _ = load_yaml_text(_laughs(levels=3))     # 9^4 = 6561 values: a fine use of anchors
    assert len(data["a3"]) == 9 and data["a3"][8][8][8] == ["lol"] * 9


@pytest.mark.parametrize("text", ["9**9**9 kg", "9^9^9 kg", "9**99999999 kg", "kg**(9**9)", "10**400 kg"])
def test_exponent_towers_are_refused_before_pint(text):
    r = python(f"from judder.units import to_si; to_si({text!r}, 'mass')")
    assert r.returncode == 1 and "ModelError" in r.stderr, r.stderr[-500:]
    assert "exponent" in r.stderr


def test_ordinary_powers_still_parse():
    from judder.units import to_si
    assert to_si("2 kg*m^2", "inertia") == 2.0
    assert to_si("1 N*m**-2", "pressure") == 1.0
    assert to_si("3 kN/mm", "stiffness") == pytest.approx(3e6)
    assert to_si("2**3 kg", "mass") == 8.0


def test_exponent_tower_in_a_csv_header_unit(tmp_path):
    csv = tmp_path / "curve.csv"
    csv.write_text("x [9**9**9 m],F [N]\n0,0\n1,10\n")
    r = python(f"from judder.model.properties import read_table; read_table({str(csv)!r})")
    assert r.returncode == 1 and "ModelError" in r.stderr and "chained exponents" in r.stderr, r.stderr[-500:]


@pytest.mark.parametrize("args, words", [
    (["full_factorial", "--k", "40"], ["1099511627776 runs", "at most 10000"]),
    (["ccd", "--k", "200"], ["200 factors", "1 to 50"]),
    (["lhs", "--k", "3", "--runs", "100000000"], ["100000000 runs"]),
    (["ccd", "--k", "3", "--center", "1000000000"], ["at most 10000"]),
])
def test_huge_designs_are_refused(args, words):
    _one_error(judder("doe", "design", *args, timeout=60), *words)


def test_huge_design_in_a_study_file(tmp_path):
    from judder.doe.study import Study
    from judder.errors import ModelError
    spec = yaml.safe_load(EXAMPLE.read_text())
    spec["factors"] = [dict(spec["factors"][0], name=f"F{i}") for i in range(30)]
    spec["design"] = {"type": "ccd"}
    p = tmp_path / "big.yaml"
    p.write_text(yaml.safe_dump(spec))
    with pytest.raises(ModelError, match="1073741885 runs"):
        Study.from_yaml(p).build_design()


# --- class 2: usage errors ----------------------------------------------------------------------
@pytest.mark.parametrize("args, words", [
    (["--bogus"], ["No such option: --bogus", "Usage: judder"]),
    (["simulate"], ["Missing argument", "Usage: judder simulate"]),
    (["nocommand"], ["No such command 'nocommand'"]),
    (["simulate", QC, "--t-end", "abc"], ["Invalid value for '--t-end'"]),
    (["doe", "design", "--nope"], ["No such option: --nope", "Usage: judder doe design"]),
])
def test_usage_errors_two_lines_status_2(args, words):
    _one_error(judder(*args), *words)


def test_help_and_version_still_exit_0():
    r = judder("--version")
    assert r.returncode == 0 and r.stdout.startswith("judder ")
    r = judder("simulate", "--help")
    assert r.returncode == 0 and "--t-end" in r.stdout


def test_the_cli_knows_the_installed_typer_exceptions():
    # typer >= 0.2x raises its own copy of click's exceptions (typer._click), not click's
    import typer

    from judder.cli import _click_exceptions
    usage = _click_exceptions()["usage"]
    try:
        from typer._click.exceptions import UsageError
        assert UsageError in usage
    except ImportError:
        import click
        assert click.exceptions.UsageError in usage
    assert typer.Exit in _click_exceptions()["exit"]


# --- class 9: option ranges ---------------------------------------------------------------------
@pytest.mark.parametrize("args, words", [
    (["simulate", QC, "--t-end", "inf"], ["--t-end", "finite"]),
    (["simulate", QC, "--t-end", "nan"], ["--t-end", "finite"]),
    (["simulate", QC, "--t-end", "-1"], ["--t-end", "positive"]),
    (["simulate", QC, "--t-end", "1e9"], ["at most 2e+07", "t_end up to 20000 s"]),
    (["simulate", QC, "--t-end", "0.0001"], ["shorter than one output interval (0.001 s"]),
    (["simulate", QC, "--output-rate", "0"], ["--output-rate", "positive"]),
    (["simulate", QC, "--step", "-0.001"], ["--step", "positive"]),
    (["frf", QC, "--input", "road", "--output", "body.z", "--f-min", "50", "--f-max", "1"], ["f_min < f_max"]),
    (["frf", QC, "--input", "road", "--output", "body.z", "--f-min", "-1"], ["0 <= f_min"]),
    (["frf", QC, "--input", "road", "--output", "body.z", "--f-max", "nan"], ["finite"]),
    (["frf", QC, "--input", "road", "--output", "body.z", "--n", "0"], ["0 frequency points: need 1 to 100000"]),
    (["paths", QC, "--input", "road", "--output", "body.z", "--n", "-5"], ["need 1 to 100000"]),
    (["modes", QC, "--f-max", "-3"], ["--f-max", "0.05 Hz"]),
])
def test_option_ranges_are_refused_with_the_allowed_range(args, words):
    _one_error(judder(*args), *words)


def test_output_values_bound_names_the_longest_run():
    from judder.errors import ModelError
    from judder.mbs.compile import compile_model
    from judder.model.load import load_model
    from judder.solve.simulate import MAX_OUTPUT_VALUES, simulate
    cm = compile_model(load_model(QC))
    n_ch = len(cm.channel_names)
    t_end = 2 * MAX_OUTPUT_VALUES / n_ch / 1000.0     # twice what fits at 1000 samples/s
    with pytest.raises(ModelError, match=r"GB of output; at most 2 GB: t_end up to"):
        simulate(cm, t_end=t_end, output_rate=1000.0)
