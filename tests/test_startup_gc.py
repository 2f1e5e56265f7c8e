"""judder.startup.gc_deferred (issue 19): no cycle collection during a start-up's burst of objects
(`judder validate`, loading the compiled code), the collector's state restored, nothing leaked."""

import gc
import subprocess
import sys
import weakref
from pathlib import Path

from judder.startup import gc_deferred

CAR = Path(__file__).resolve().parents[1] / "src/judder/data/vehicles/compact_car/compact_car.yaml"


class _Node:
    pass


def test_no_collection_inside_and_the_state_restored():
    runs = []

    def count(phase, info):
        if phase == "start":
            runs.append(info["generation"])
    gc.callbacks.append(count)
    try:
        assert gc.isenabled()
        with gc_deferred():
            junk = [[k] for k in range(20000)]        # enough to trigger several collections
            del junk
        assert runs == [] and gc.isenabled()
        gc.disable()
        with gc_deferred():
            pass
        assert not gc.isenabled()                   # a disabled collector stays disabled
    finally:
        gc.enable()
        gc.callbacks.remove(count)


def test_cycles_made_inside_are_still_collected():
    with gc_deferred():
        a = _Node()
        a.self = a                                  # a cycle: only the collector frees it
        ref = weakref.ref(a)
        del a
    assert ref() is not None                        # not collected inside the block
    gc.collect()
    assert ref() is None                            # and not frozen out of reach afterwards


_COUNT = """
import gc, sys
runs = []
gc.callbacks.append(lambda phase, info: runs.append(1) if phase == "start" else None)
{body}
print("COLLECTIONS", len(runs))
"""


def _collections(body: str) -> int:
    out = subprocess.run([sys.executable, "-c", _COUNT.format(body=body)], capture_output=True, text=True,
                         timeout=900)
    line = [ln for ln in out.stdout.splitlines() if ln.startswith("COLLECTIONS")]
    assert line, out.stdout + out.stderr
    return int(line[-1].split()[1])


def test_validate_and_loading_the_compiled_code_run_without_collections():
    # the count starts after the imports: validate's model read, the Numba set-up and code load
    # (the command line's own parsing around it still collects: it is short, and a long command
    # must not run without the collector)
    n_val = _collections("import judder.cli as c, judder.model.cli as v\n"
                         "inner = v.validate\n"
                         "def counted(*a, **k):\n    gc.collect(); runs.clear(); s = inner(*a, **k)\n"
                         "    counted.n = len(runs); return s\n"
                         "v.validate = counted\n"
                         f"sys.argv = ['judder', 'validate', {str(CAR)!r}]\n"
                         "try:\n    c.main()\nexcept SystemExit:\n    pass\n"
                         "runs[:] = [1] * counted.n")
    n_code = _collections("import judder.mbs.compile\ngc.collect(); runs.clear()\n"
                          "from judder.mbs.codegen import compiled_module\ncompiled_module()")
    assert (n_val, n_code) == (0, 0)
