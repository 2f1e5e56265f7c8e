"""The kernels' cache keyed by the compiled closure, and the compile helpers' argument types
(judder.mbs.kernel_cache, judder.mbs.warmup; issue 19)."""

import json
import os
import subprocess
import sys

import numpy as np

# compile one closure function (a tyre helper) and say where its cache is and whether it was loaded;
# argv[1] = "edited": the closure's hash is changed first, as an edit to any of its files changes it
_PROBE = """
import json, sys
from judder import jit
from judder.mbs import codegen
if sys.argv[1] == "edited":
    real = codegen.closure
    codegen.closure = lambda *a: (real(*a)[0][::-1], real(*a)[1])
from judder.tire import mf
jit.activate()
mf._cos_atan(0.5)
st = mf._cos_atan.stats
print(json.dumps({"path": st.cache_path, "hits": sum(st.cache_hits.values()),
                  "misses": sum(st.cache_misses.values()), "stamp": codegen.closure()[0]}))
"""


def _probe(cache, mode="plain"):
    env = {**os.environ, "JUDDER_CACHE_DIR": str(cache)}
    r = subprocess.run([sys.executable, "-c", _PROBE, mode], capture_output=True, text=True, env=env, timeout=300)
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout.strip().splitlines()[-1])


def test_a_kernel_is_cached_under_the_closure_hash_and_loaded_only_with_that_hash(tmp_path):
    first = _probe(tmp_path)
    assert first["misses"] == 1 and first["hits"] == 0
    assert first["path"] == str(tmp_path / "kernels" / first["stamp"] / "judder.tire.mf")
    assert any(p.suffix == ".nbc" for p in (tmp_path / "kernels" / first["stamp"] / "judder.tire.mf").iterdir())
    again = _probe(tmp_path)
    assert again["hits"] == 1 and again["misses"] == 0 and again["path"] == first["path"]
    # another closure (a helper in another file edited): compiled anew in a folder of its own, where
    # Numba's own cache, keyed by the function's file alone, would load the stale code
    edited = _probe(tmp_path, "edited")
    assert edited["misses"] == 1 and edited["hits"] == 0 and edited["path"] != first["path"]


def _call_types(disp, nargs):
    """The argument types of the calls with ``nargs`` arguments in compiled ``disp``."""
    cres = disp.overloads[disp.signatures[0]]
    return [tuple(sig.args) for sig in cres.type_annotation.calltypes.values()
            if sig is not None and len(sig.args) == nargs]


def test_the_helpers_compile_each_kernel_for_the_types_the_generated_code_passes():
    from numba import njit, typeof

    from judder.elements.registry import families
    from judder.mbs import codegen, warmup
    codegen.compiled_module()
    cm = warmup._sample()
    for k, fam in enumerate(families().values()):
        src = "\n".join(["def probe(t, y, u, ydot, M, W):", "    ip, fp, tab, rng = M.ip, M.fp, M.tab, M.rng",
                         "    kin, F, eout = W[0], W[1], W[2]", *codegen.kernel_call(k, fam)])
        ns = {f"_k{k}": fam.kernel}
        exec(src, ns)
        probe = njit(ns["probe"])
        W = cm.work()
        probe(0.0, cm.y0.copy(), W[4], np.empty(cm.n), cm.M, W)
        args = warmup._kernel_args(cm, fam)
        want = tuple(typeof(a) for a in args)
        got = _call_types(probe, len(args))
        assert got == [want], (fam.name, got, want)


def test_old_compiled_code_is_pruned_and_what_is_in_use_kept(tmp_path):
    import time

    from judder.mbs.codegen import PRUNE_AFTER_S, prune_cache
    now = time.time()
    old, recent, current = "judder_gen_0000000000000001", "judder_gen_0000000000000002", "judder_gen_0000000000000003"
    (tmp_path / "__pycache__").mkdir()
    for name, age in ((old, 2 * PRUNE_AFTER_S), (recent, 2 * PRUNE_AFTER_S), (current, 3 * PRUNE_AFTER_S)):
        files = [tmp_path / f"{name}.py", tmp_path / "__pycache__" / f"{name}.rhs-37.py311.nbi"]
        for f in files:
            f.write_text("x")
            os.utime(f, (now - age, now - age))
    (tmp_path / f"{recent}.used").touch()          # its source is old, but a process used it today
    kold, knew = tmp_path / "kernels" / "aaaa", tmp_path / "kernels" / "bbbb"
    for d, age in ((kold, 2 * PRUNE_AFTER_S), (knew, 0)):
        d.mkdir(parents=True)
        (d / ".used").touch()
        os.utime(d / ".used", (now - age, now - age))
        os.utime(d, (now - age, now - age))
    gone = prune_cache(tmp_path, current, now)
    assert sorted(gone) == sorted([old, "kernels/aaaa"])
    assert not (tmp_path / f"{old}.py").exists() and not any((tmp_path / "__pycache__").glob(f"{old}.*"))
    assert (tmp_path / f"{recent}.py").exists() and (tmp_path / f"{current}.py").exists()
    assert any((tmp_path / "__pycache__").glob(f"{current}.*")) and knew.is_dir() and not kold.exists()
