"""BLAS thread cap (issue 21 item 3): the CLI entry and study workers run BLAS at one thread; the
statics' LAPACK step runs at one thread and leaves the caller's setting alone.

Each check runs in a fresh interpreter: a cap is process-wide and this test process must stay as
it was."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap

import pytest

pytest.importorskip("threadpoolctl")
CORES = os.cpu_count() or 1


def _run(code: str, tmp_path, **env) -> dict:
    e = {k: v for k, v in os.environ.items()
         if k not in ("OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "OMP_NUM_THREADS", "JUDDER_BLAS_THREADS")}
    e.update(env)
    script = tmp_path / "probe.py"
    script.write_text(textwrap.dedent(code))
    out = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, env=e, timeout=300)
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout.strip().splitlines()[-1])


def test_cli_entry_caps_loaded_and_later_loaded_blas(tmp_path):
    d = _run("""
        import json
        import numpy                                # numpy's OpenBLAS loaded before main()
        from judder.blas import blas_threads
        before = blas_threads()
        import sys
        import judder.cli as cli
        @cli.app.command("blas-probe")
        def probe():
            import scipy.linalg                     # scipy's own OpenBLAS loaded after the cap
            print(json.dumps({"before": before, "after": blas_threads()}))
        sys.argv = ["judder", "blas-probe"]
        cli.main()
    """, tmp_path)
    assert d["after"] == 1
    if CORES > 1:
        assert d["before"] > 1                      # the cap, not the machine, made it 1


def test_env_override_leaves_the_libraries_default(tmp_path):
    d = _run("""
        import json
        import scipy.linalg
        from judder.blas import blas_threads, limit_blas_threads
        before = blas_threads()
        print(json.dumps({"cap": limit_blas_threads(), "before": before, "after": blas_threads()}))
    """, tmp_path, JUDDER_BLAS_THREADS="0")
    assert d["cap"] is None and d["after"] == d["before"]


def test_study_workers_run_blas_at_one_thread(tmp_path):
    d = _run("""
        import json
        import scipy.linalg
        from judder.blas import blas_threads
        from judder.doe.runner import run_tasks

        def evaluator(params):
            import scipy.linalg
            return {"threads": blas_threads()}

        if __name__ == "__main__":
            got = {}
            run_tasks(evaluator, [(0, {}), (1, {})], lambda k, r: got.update({k: r}), workers=2,
                      progress=False)
            print(json.dumps({"parent": blas_threads(),
                              "workers": [got[k]["responses"]["threads"] for k in (0, 1)]}))
    """, tmp_path)
    assert d["workers"] == [1.0, 1.0]
    if CORES > 1:
        assert d["parent"] > 1                      # the worker initialiser capped, not the parent


def test_statics_step_runs_at_one_thread_and_restores(tmp_path):
    d = _run("""
        import json
        import numpy as np
        import scipy.linalg
        from threadpoolctl import threadpool_info
        from judder.blas import blas_threads
        from judder.solve import statics
        seen = []
        real = scipy.linalg.lstsq
        def spy(*a, **k):
            seen.append(blas_threads())
            return real(*a, **k)
        scipy.linalg.lstsq = spy
        before = blas_threads()
        A = np.random.default_rng(0).normal(size=(6, 9))
        dx = statics._min_norm_step(A, np.ones(6))
        print(json.dumps({"before": before, "inside": seen, "after": blas_threads(),
                          "ok": bool(np.allclose(A @ dx, -np.ones(6)))}))
    """, tmp_path)
    assert d["inside"] == [1] and d["ok"]
    assert d["after"] == d["before"]
    if CORES > 1:
        assert d["before"] > 1
