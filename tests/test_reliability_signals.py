"""Issue 17, classes 3 and 4: an interrupted job says where it stopped, exits 130, keeps finished
study runs and leaves no partial file; a study's workers die with their parent however it ends."""

import contextlib
import os
import signal
import sqlite3
import subprocess
import sys
import time
from importlib import resources
from pathlib import Path

import psutil
import pytest
import yaml

QC = resources.files("judder") / "data" / "models" / "quarter_car.yaml"
EXAMPLE = resources.files("judder") / "data" / "studies" / "paper_j_standin.yaml"


def _popen(args, **kw):
    # SIGINT restored (a background or xdist parent may ignore it, and Python then keeps ignoring it);
    # a session of its own so a failed test can end the whole group
    def child():
        signal.signal(signal.SIGINT, signal.SIG_DFL)
    return subprocess.Popen([sys.executable, "-m", "judder.cli", *args], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, preexec_fn=child, start_new_session=True, **kw)


def _end(proc):
    """Kill whatever is left of the process group (the command and any worker)."""
    with contextlib.suppress(ProcessLookupError):
        os.killpg(proc.pid, signal.SIGKILL)
    proc.wait(10)


def _slow_study(tmp_path, delay=0.4) -> Path:
    spec = yaml.safe_load(EXAMPLE.read_text())
    spec.update(evaluator_options={"delay": delay}, steps=["fit"])
    p = tmp_path / "slow.yaml"
    p.write_text(yaml.safe_dump(spec))
    return p


def _stored(db: Path) -> int:
    if not db.exists():
        return 0
    try:
        con = sqlite3.connect(db)
        try:
            return con.execute("SELECT COUNT(*) FROM runs").fetchone()[0]
        finally:
            con.close()
    except sqlite3.OperationalError:
        return 0


def _wait_runs(proc, db: Path, n: int, limit: float = 120.0) -> None:
    t0 = time.time()
    while time.time() - t0 < limit and proc.poll() is None and _stored(db) < n:
        time.sleep(0.1)
    assert proc.poll() is None, proc.communicate()[1]
    assert _stored(db) >= n


def _dead(procs, limit: float = 10.0) -> list:
    t0 = time.time()
    left = procs
    while time.time() - t0 < limit:
        left = []
        for p in procs:
            try:
                if p.is_running() and p.status() != psutil.STATUS_ZOMBIE:
                    left.append(p)
            except psutil.NoSuchProcess:
                pass
        if not left:
            break
        time.sleep(0.2)
    return left


def test_interrupted_simulate_says_where_exits_130_writes_nothing(tmp_path):
    warm = _popen(["simulate", str(QC), "--t-end", "0.5"])   # compile or load the cached code first
    t0 = time.time()
    assert warm.wait(600) == 0, warm.stderr.read()
    start_s = time.time() - t0
    out = tmp_path / "run.parquet"
    proc = _popen(["simulate", str(QC), "--t-end", "8000", "-o", str(out)])
    try:
        time.sleep(start_s + 3.0)
        assert proc.poll() is None
        os.kill(proc.pid, signal.SIGINT)
        stdout, stderr = proc.communicate(timeout=60)
    finally:
        _end(proc)
    assert proc.returncode == 130, stderr
    assert "simulation stopped at t = " in stderr and "of 8000 s" in stderr and "not written" in stderr
    assert "Traceback" not in stderr and stdout == ""
    assert list(tmp_path.iterdir()) == []      # neither the result nor a temporary part of it


@pytest.mark.parametrize("sig, code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_interrupted_study_keeps_runs_stops_workers(tmp_path, sig, code):
    p = _slow_study(tmp_path)
    db = tmp_path / "slow.sqlite"
    proc = _popen(["study", str(p), "--workers", "2"])
    try:
        _wait_runs(proc, db, 3)
        workers = psutil.Process(proc.pid).children(recursive=True)
        assert len(workers) >= 2
        os.kill(proc.pid, sig)
        stdout, stderr = proc.communicate(timeout=60)
    finally:
        _end(proc)
    assert proc.returncode == code, stderr
    n = _stored(db)
    assert 3 <= n < 25
    assert f"{n} of 25 design runs are in {db}" in stderr and "--resume" in stderr
    assert "Traceback" not in stderr
    assert not (tmp_path / "slow-report.html").exists()
    assert _dead(workers) == []
    # the runs kept are whole: a resume runs only the rest
    from judder.doe.study import run_study
    res = run_study(p, resume=True, workers=2, progress=False)
    assert res["resumed_runs"] == n and res["executed_runs"] == 25 - n


def test_killed_study_leaves_no_worker(tmp_path):
    p = _slow_study(tmp_path, delay=2.0)
    db = tmp_path / "slow.sqlite"
    proc = _popen(["study", str(p), "--workers", "2"])
    try:
        _wait_runs(proc, db, 1)
        workers = psutil.Process(proc.pid).children(recursive=True)
        assert len(workers) >= 2
        os.kill(proc.pid, signal.SIGKILL)     # the study process only, not its group
        proc.wait(10)
        left = _dead(workers)
    finally:
        _end(proc)
    assert left == [], f"workers outlived their killed parent: {left}"
