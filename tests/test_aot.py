"""The runs' entry points built ahead of time (judder.mbs.aot, issue 19): the same numbers to the bit
as the JIT's code, no Numba in a cached run, the JIT whenever the types differ or the build is
damaged or cannot be made."""

import collections
import json
import os
import subprocess
import sys

import numpy as np
import pytest

from judder.mbs import aot

Pair = collections.namedtuple("Pair", "a b")
Other = collections.namedtuple("Other", "a b")


def _samples():
    a = np.zeros((4, 3))
    ro = np.zeros(3)
    ro.flags.writeable = False
    return [1.0, 2, True, np.float64(1.0), np.zeros(3), np.zeros(0), np.zeros(3, dtype=np.int64),
            np.zeros(3, dtype=np.float32), a, np.asfortranarray(a), a[:, 1], a[1:3], a[::2], a.T, ro,
            np.zeros((2, 2, 2)), Pair(np.zeros(2), np.zeros(2)), Pair(np.zeros(2), np.zeros(2, np.int64)),
            Other(np.zeros(2), np.zeros(2)), (np.zeros(2), np.zeros(2)), (np.zeros(2), 1.0), ()]


def test_equal_fingerprints_mean_equal_numba_types():
    """The check that guards the build's fixed signatures: two arguments with one fingerprint get
    one Numba type (else the build would read an array as another), and the kinds that change the
    type (dtype, dimensions, layout, read-only, tuple class or items) change the fingerprint."""
    from numba import typeof
    s = _samples()
    fp = [aot.fingerprint(x) for x in s]
    ty = [typeof(x) for x in s]
    for i in range(len(s)):
        for j in range(len(s)):
            if fp[i] == fp[j]:
                assert ty[i] == ty[j], (s[i], s[j])
    # and one Numba type has one fingerprint but for a float and a NumPy float (the build takes floats)
    split = {(i, j) for i in range(len(s)) for j in range(len(s)) if ty[i] == ty[j] and fp[i] != fp[j]}
    assert split == {(0, 3), (3, 0)}
    assert len(set(ty)) > 12          # the samples do differ


def _ensure_build():
    if not aot.up_to_date():
        from judder.mbs.warmup import compile_all
        compile_all()
    aot._state.clear()
    assert aot.up_to_date(), "no ahead-of-time build (see judder compile's message)"


_RUN = """
import hashlib, json, sys
import numpy as np
from judder.maneuvers.base import run_maneuver
from judder.maneuvers.judder_braking import judder_braking
run = run_maneuver(judder_braking(speed_end="179 km/h"), None, progress=False)
cm = run.cm
h = hashlib.sha256()
for k in sorted(run.result.channels):
    h.update(np.ascontiguousarray(run.result.channels[k]).tobytes())
y = cm.y0 + 1e-4
for a in (cm.f(0.01, y), cm.jacobian(0.01, y), cm.sensors(0.01, y)):
    h.update(a.tobytes())
print(json.dumps({"hash": h.hexdigest(), "numba": "numba" in sys.modules,
                  "steps": run.result.metadata["stats"]["steps"]}))
"""


def _run(aot_on: bool) -> dict:
    env = {**os.environ, "JUDDER_AOT": "1" if aot_on else "0"}
    r = subprocess.run([sys.executable, "-c", _RUN], capture_output=True, text=True, env=env, timeout=900)
    assert r.returncode == 0, r.stderr[-3000:]
    return json.loads(r.stdout.strip().splitlines()[-1])


def test_a_cached_run_with_the_build_loads_no_numba_and_gives_the_jit_numbers_to_the_bit():
    """A short judder run of the default car (statics, pre-roll, the loop: every entry point) and
    the car's rates, Jacobian and sensors at a nudged state: bit-identical with the build and with
    Numba's JIT, and only the latter imports Numba."""
    _ensure_build()
    with_build, jit = _run(True), _run(False)
    assert with_build["hash"] == jit["hash"] and with_build["steps"] == jit["steps"] > 100
    assert not with_build["numba"] and jit["numba"]


def test_other_argument_types_go_to_the_jit():
    from judder.mbs.compile import compile_model
    from judder.model.examples import example_path
    from judder.model.load import load_model
    _ensure_build()
    cm = compile_model(load_model(example_path("quarter_car")))
    W = cm.work()
    args = (0.0, cm.y0.copy(), cm.M, W, np.zeros(0), np.empty(cm.n))
    assert aot.entry("f_eval", args) is not None
    for bad in ((0.0, cm.y0.astype(np.float32)) + args[2:],          # another dtype
                (0.0, np.tile(cm.y0, (2, 1))[:, 0]) + args[2:],       # not contiguous
                (np.float64(0.0),) + args[1:],                        # another scalar type
                args[:3] + (W[:4],) + args[4:]):                       # another tuple
        assert aot.entry("f_eval", bad) is None
    assert aot.entry("f_eval", args[:-1]) is None                     # another arity


@pytest.mark.parametrize("damage", ["truncated", "no library", "bad manifest", "foreign library", "wrong shape"])
def test_a_damaged_build_is_removed_and_the_run_uses_the_jit(tmp_path, monkeypatch, capsys, damage):
    from judder.mbs.codegen import module_name
    _ensure_build()
    name = aot.build_name(module_name())
    man = aot.folder() / f"{name}.json"
    so = aot.folder() / json.loads(man.read_text())["library"]
    (tmp_path / so.name).write_bytes(so.read_bytes()[:4096])
    text = man.read_text()
    if damage == "foreign library":        # a manifest may only name a library of its own build
        text = text.replace(so.name, "../" + so.name)
    if damage == "wrong shape":            # JSON, but not a manifest
        text = json.dumps({**json.loads(text), "entries": ["integrate"]})
    (tmp_path / man.name).write_text("{" if damage == "bad manifest" else text)
    if damage == "no library":
        (tmp_path / so.name).unlink()
    monkeypatch.setattr(aot, "folder", lambda: tmp_path)
    aot._state.clear()
    try:
        assert aot.entry("integrate", ()) is None
        err = capsys.readouterr().err
        assert "could not be loaded" in err and str(tmp_path) in err and "judder compile" in err
        left = sorted(p.name for p in tmp_path.iterdir())
        # removed, so the next judder compile rebuilds (an unreadable manifest names no library)
        assert left == ([so.name] if damage in ("bad manifest", "foreign library", "wrong shape") else [])
    finally:
        aot._state.clear()


def test_a_build_replaced_while_loading_is_left_alone(tmp_path, monkeypatch):
    """A process that read a manifest another build has since replaced removes nothing."""
    man = tmp_path / "judder_aot_x.json"
    man.write_text("new")
    (tmp_path / "judder_aot_x.aaaa.so").write_text("old library")
    aot._remove(man, "old", tmp_path / "judder_aot_x.aaaa.so")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["judder_aot_x.aaaa.so", "judder_aot_x.json"]
    aot._remove(man, "new", tmp_path / "judder_aot_x.aaaa.so")
    assert not any(tmp_path.iterdir())


def test_a_failed_build_says_so_and_leaves_nothing(tmp_path, monkeypatch):
    """No C compiler (here: the compiler raising) gets one line, no half-written files, and a
    marker that keeps later judder compiles of this version from trying again."""
    import warnings
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        import numba.pycc

    class Broken(numba.pycc.CC):
        def compile(self):
            raise OSError("no cc here")
    monkeypatch.setattr(numba.pycc, "CC", Broken)
    monkeypatch.setattr(aot, "folder", lambda: tmp_path)
    aot._state.clear()
    said = []
    from judder.mbs.warmup import _main_workload
    with aot.recording() as types:                  # what judder compile records
        _main_workload()
    try:
        assert aot.build(types, said.append) is False
        # a marker says why, so the next judder compile of this version does not try again
        marker = [p.name for p in tmp_path.iterdir()]
        assert len(marker) == 1 and marker[0].endswith(".failed")
        assert "no cc here" in (tmp_path / marker[0]).read_text()
        assert aot.up_to_date()
    finally:
        aot._state.clear()
    assert "no cc here" in said[-1] and "Numba's cache" in said[-1] and marker[0] in said[-1]


def test_a_build_needs_every_entry_point_recorded():
    with pytest.raises(RuntimeError, match="did not call integrate"):
        aot.build({e: None for e in aot.ENTRIES if e != "integrate"})


def test_the_key_changes_with_what_the_code_depends_on(monkeypatch, tmp_path):
    import importlib.metadata

    from judder.mbs.codegen import module_name
    base = aot.build_name("judder_gen_x")
    assert aot.build_name("judder_gen_y") != base
    with monkeypatch.context() as m:
        m.setattr(aot, "_cpu", lambda: "another cpu")
        assert aot.build_name("judder_gen_x") != base
    # Numba's version through the generated module's name, which the key takes
    assert aot.build_name("judder_gen_x") == base
    real = module_name()
    monkeypatch.setenv("JUDDER_CACHE_DIR", str(tmp_path))       # its source-hash index elsewhere
    version = importlib.metadata.version
    monkeypatch.setattr(importlib.metadata, "version", lambda d: "0.0-other" if d == "numba" else version(d))
    assert module_name() != real


def test_turned_off_by_the_environment(monkeypatch):
    monkeypatch.setenv("JUDDER_AOT", "0")
    aot._state.clear()
    try:
        assert aot.entry("integrate", ()) is None and aot.up_to_date()
    finally:
        aot._state.clear()


_TIRE = """
import hashlib, json, sys
import numpy as np
from judder.tire import default_tire_path, evaluate, load_tir
P = load_tir(default_tire_path())
g = np.meshgrid(np.linspace(0, 9000, 7), np.linspace(-0.3, 0.3, 9), np.linspace(-0.2, 0.2, 9),
                np.linspace(-0.05, 0.05, 3), indexing="ij")
r = evaluate(P, g[0], kappa=g[1], alpha=g[2], gamma=g[3], vx=20.0)
h = hashlib.sha256(b"".join(np.ascontiguousarray(r[k]).tobytes() for k in sorted(r)))
print(json.dumps({"hash": h.hexdigest(), "numba": "numba" in sys.modules, "n": int(g[0].size)}))
"""


def test_the_magic_formula_of_tire_eval_needs_no_numba_and_gives_the_jit_numbers():
    """`judder tire eval`'s vectorised Magic Formula from the build: a grid of loads, slips and
    cambers bit-identical with the JIT's, without importing Numba; and the command itself."""
    _ensure_build()
    res = {}
    for on in (True, False):
        env = {**os.environ, "JUDDER_AOT": "1" if on else "0"}
        r = subprocess.run([sys.executable, "-c", _TIRE], capture_output=True, text=True, env=env, timeout=600)
        assert r.returncode == 0, r.stderr[-3000:]
        res[on] = json.loads(r.stdout.strip().splitlines()[-1])
    assert res[True]["hash"] == res[False]["hash"] and res[True]["n"] == 1701
    assert not res[True]["numba"] and res[False]["numba"]
    from judder.tire import default_tire_path
    probe = ("import sys\nsys.argv = ['judder', 'tire', 'eval', sys.argv[1], '--fz', '4000', '--kappa', '0.05', "
             "'--json']\nfrom judder.cli import main\ntry:\n    main()\nexcept SystemExit as e:\n"
             "    assert not e.code\nprint('NUMBA', 'numba' in sys.modules, 'SCIPY', 'scipy' in sys.modules)\n")
    r = subprocess.run([sys.executable, "-c", probe, str(default_tire_path())], capture_output=True, text=True,
                       timeout=600)
    assert r.returncode == 0, r.stderr[-3000:]
    assert r.stdout.split()[-4:] == ["NUMBA", "False", "SCIPY", "False"], r.stdout[-500:]


def test_prune_keeps_the_current_and_recent_builds(tmp_path, monkeypatch):
    import time
    monkeypatch.setattr(aot, "folder", lambda: tmp_path)
    old = time.time() - 40 * 86400
    for stem, t in (("judder_aot_keep", old), ("judder_aot_recent", None), ("judder_aot_old", old)):
        (tmp_path / f"{stem}.json").write_text(json.dumps({"library": f"{stem}.h1.so"}))
        for f in (f"{stem}.json", f"{stem}.h1.so", f"{stem}.h0.so"):    # h0: a replaced build's
            (tmp_path / f).touch()
            if t:
                os.utime(tmp_path / f, (t, t))
    (tmp_path / ".build-killed").mkdir()
    os.utime(tmp_path / ".build-killed", (old, old))
    (tmp_path / ".build-running").mkdir()
    aot.prune("judder_aot_keep")
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        ".build-running", "judder_aot_keep.h1.so", "judder_aot_keep.json", "judder_aot_recent.h0.so",
        "judder_aot_recent.h1.so", "judder_aot_recent.json"]


def test_a_calls_own_arrays_are_not_kept_and_few_tuples_are():
    """The fingerprints of tuples are kept (their items cannot change), a bounded few; a call's own
    arguments are not, so a run's state history is freed when the run is."""
    import gc
    import weakref
    big = np.zeros(10 ** 6)
    ref = weakref.ref(big)
    inner = (np.zeros(2), np.zeros(3, dtype=np.int64))
    first = aot.signature((1.0, big, inner))
    assert aot.signature((1.0, np.zeros(5), (np.zeros(7), np.zeros(1, dtype=np.int64)))) == first
    del big
    gc.collect()
    assert ref() is None
    for _ in range(100):
        aot.fingerprint((np.zeros(1),))
    assert len(aot._memo) <= 16


def test_the_car_frf_from_the_build_is_the_jits_without_numba():
    """The analyses' calls (linearisation's rates and Jacobian, the inputs held at t = 0, the
    sensors of given rates) go to the build too: `judder car frf` prints the same JSON either way
    and imports no Numba with the build."""
    _ensure_build()
    probe = ("import sys\nsys.argv = ['judder', 'car', 'frf', '--json']\nfrom judder.cli import main\n"
             "try:\n    main()\nexcept SystemExit as e:\n    assert not e.code\n"
             "print('NUMBA', 'numba' in sys.modules)\n")
    out = {}
    for on in (True, False):
        env = {**os.environ, "JUDDER_AOT": "1" if on else "0"}
        r = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, env=env, timeout=900)
        assert r.returncode == 0, r.stderr[-3000:]
        text, _, flag = r.stdout.rpartition("NUMBA")
        out[on] = (text, flag.split())
    assert out[True][0] == out[False][0] and len(out[True][0]) > 1000
    assert out[True][1] == ["False"] and out[False][1] == ["True"]
