"""Issue 21 item 7: the heavy libraries load only for the commands that use them."""

import subprocess
import sys
from pathlib import Path

import pytest

# not "dask": pint imports dask.base (about 0.06 s) whenever dask is installed, which the test extra
# does; a default install without judder[dask] has none of it
HEAVY = ("statsmodels", "asammdf", "pyDOE3", "distributed", "matplotlib")
CAR = Path(__file__).resolve().parents[1] / "src/judder/data/vehicles/compact_car/compact_car.yaml"

# runs the CLI in a fresh interpreter, then prints which heavy packages it left in sys.modules
_PROBE = """
import sys
sys.argv = ["judder"] + sys.argv[1:]
from judder.cli import main
try:
    main()
except SystemExit as exc:
    assert not exc.code, f"exit status {{exc.code}}"   # a command that failed early proves nothing
print("LOADED", *sorted(m for m in {heavy!r} if m in sys.modules))
"""


def _loaded(*args: str) -> list[str]:
    out = subprocess.run(
        [sys.executable, "-c", _PROBE.format(heavy=HEAVY), *args], capture_output=True, text=True, timeout=300
    )
    line = [ln for ln in out.stdout.splitlines() if ln.startswith("LOADED")]
    assert line, out.stdout + out.stderr
    return line[-1].split()[1:]


@pytest.mark.parametrize("args", [("--help",), ("validate", str(CAR)), ("study", "--help")])
def test_light_commands_do_not_import_heavy_libraries(args):
    assert _loaded(*args) == []


# issue 19: what a start imports. pint (0.2-0.3 s with its registry), scipy.interpolate (0.2-0.3 s),
# scipy.optimize, pandas and plotting never; Numba (0.25 s) and SciPy only where compiled code runs
# (the element modules' kernels wait for it: judder.jit; validate packs a model without compiling,
# tire eval calls the compiled Magic Formula, for which Numba loads scipy.linalg's BLAS).
START = ("pint", "scipy.interpolate", "scipy.optimize", "scipy.signal", "scipy.sparse", "pandas", "matplotlib",
         "plotly", "dask", "pyarrow")
TIR = CAR.parents[2] / "tires" / "PacejkaBook_Defaults.tir"


@pytest.mark.parametrize("args,also", [
    (("--help",), ("numba", "scipy", "pydantic")),
    (("validate", str(CAR)), ("numba", "scipy", "llvmlite")),
    (("tire", "eval", str(TIR), "--fz", "4000"), ()),
])
def test_a_start_imports_only_what_the_command_uses(args, also):
    probe = _PROBE.replace("{heavy!r}", repr(HEAVY + START + also))
    out = subprocess.run([sys.executable, "-c", probe, *args], capture_output=True, text=True, timeout=600)
    line = [ln for ln in out.stdout.splitlines() if ln.startswith("LOADED")]
    assert line, out.stdout + out.stderr
    assert line[-1].split()[1:] == []


def test_the_small_model_start_imports_no_unit_or_interpolation_library():
    from judder.bench import _FIRST_STEP
    code = _FIRST_STEP + f"; import sys; print('LOADED', *sorted(m for m in {START!r} if m in sys.modules))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=900)
    line = [ln for ln in out.stdout.splitlines() if ln.startswith("LOADED")]
    assert line, out.stdout + out.stderr
    assert line[-1].split()[1:] == []


def test_design_module_imports_pydoe3_only_when_a_design_needs_it():
    code = (
        "import sys, judder.doe.designs as d; a = 'pyDOE3' in sys.modules; "
        "d.plackett_burman(['a', 'b', 'c']); print(a, 'pyDOE3' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, check=True)
    assert out.stdout.split() == ["False", "True"]


def test_dask_backend_without_the_extra_names_it(monkeypatch):
    from judder.doe import runner
    from judder.errors import StudyError

    monkeypatch.setitem(sys.modules, "distributed", None)  # import fails as if not installed
    with pytest.raises(StudyError, match=r"pip install 'judder\[dask\]'"):
        runner._run_dask(None, [], None, "tcp://127.0.0.1:1")


# issue 19, session 7: a command imports its own command group only (the root lists which group
# defines which command), and judder's version (importlib.metadata) is looked up for --version only
def test_the_group_table_names_every_command_its_module_registers():
    import importlib

    import typer

    from judder import cli
    for mod, names in cli._GROUPS.items():
        app = typer.Typer()
        importlib.import_module(mod).register(app)
        got = [c.name or c.callback.__name__.replace("_", "-") for c in app.registered_commands]
        got += [g.name for g in app.registered_groups]
        assert sorted(got) == sorted(names), mod


@pytest.mark.parametrize("args,own", [
    (("validate", str(CAR)), "judder.model.cli"),
    (("--allow-outside", "tire", "--help"), "judder.tire.cli"),
])
def test_a_command_imports_only_its_own_group(args, own):
    from judder import cli
    others = tuple(m for m in cli._GROUPS if m != own)
    probe = _PROBE.replace("{heavy!r}", repr(others + (own,)))
    out = subprocess.run([sys.executable, "-c", probe, *args], capture_output=True, text=True, timeout=300)
    line = [ln for ln in out.stdout.splitlines() if ln.startswith("LOADED")]
    assert line, out.stdout + out.stderr
    assert line[-1].split()[1:] == [own]


def test_help_lists_every_group_without_the_version_lookup_and_version_still_prints():
    from judder import cli
    probe = _PROBE.replace("{heavy!r}", repr(("importlib.metadata",)))
    out = subprocess.run([sys.executable, "-c", probe, "--help"], capture_output=True, text=True, timeout=300)
    assert out.stdout.splitlines()[-1] == "LOADED"
    for names in cli._GROUPS.values():
        for name in names:
            assert f" {name} " in out.stdout, name
    out = subprocess.run([sys.executable, "-m", "judder.cli", "--version"], capture_output=True, text=True, timeout=300)
    assert out.stdout.startswith("judder ") and out.returncode == 0
