"""`judder bench start`: every figure measured from a process that succeeded, the Numba floor beside
them, and the .pyc figures where PYTHONDONTWRITEBYTECODE is set (issue 19)."""

import math

import pytest

from judder.bench import bench_start

FIGURES = ("help_s", "validate_default_car_s", "first_step_small_model_s")


@pytest.mark.parametrize("no_pyc", ["1", None])
def test_bench_start_reports_every_figure(monkeypatch, no_pyc):
    if no_pyc:
        monkeypatch.setenv("PYTHONDONTWRITEBYTECODE", no_pyc)
    else:
        monkeypatch.delenv("PYTHONDONTWRITEBYTECODE", raising=False)
        monkeypatch.setenv("PYTHONPYCACHEPREFIX", "/nonexistent-judder-test")   # writes nothing into src/
    r = bench_start(repeats=1)
    assert set(r["targets_s"]) == set(FIGURES)
    for k in FIGURES + ("numba_floor_s", "first_step_jit_s"):
        assert 0 < r[k] < math.inf, k
    assert r["dont_write_bytecode"] is bool(no_pyc)
    if no_pyc:
        assert set(r["with_bytecode"]) == set(FIGURES)
        assert all(0 < v < math.inf for v in r["with_bytecode"].values())
    else:
        assert "with_bytecode" not in r


def test_a_failing_command_says_what_it_printed(monkeypatch):
    import judder.bench as b
    monkeypatch.setattr(b, "_FIRST_STEP", "import sys; sys.exit(' '.join(['no', 'model', 'here']))")
    with pytest.raises(Exception, match="no model here"):
        bench_start(repeats=1)


def test_a_cached_first_step_imports_no_scipy_linalg_and_blas_still_compiles():
    """Numba's one-off BLAS check at set-up is answered from the installed files (judder.mbs.codegen
    ``_blas_check_from_files``): a cached model's first step imports no scipy.linalg (0.15-0.2 s),
    and a function using BLAS compiles and runs afterwards, Numba's own check then importing it."""
    import subprocess
    import sys
    code = ("import sys\nfrom judder.bench import _FIRST_STEP\nexec(_FIRST_STEP)\n"
            "print('linalg' if 'scipy.linalg' in sys.modules else 'none')\n"
            "import numpy as np\nfrom numba import njit\n"
            "f = njit(lambda a, b: np.dot(a, b))\nprint(f(np.eye(3) * 2.0, np.ones(3)).sum())\n"
            "print('linalg' if 'scipy.linalg' in sys.modules else 'none')\n")
    import os
    env = {**os.environ, "JUDDER_AOT": "0"}     # Numba's cache, not the ahead-of-time build
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=600, env=env)
    assert out.returncode == 0, out.stderr[-2000:]
    assert out.stdout.split() == ["none", "6.0", "linalg"], out.stdout
