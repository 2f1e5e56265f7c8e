"""Start-up helpers (issue 19).

A process's start makes a burst of long-lived objects (modules, pydantic validators, Numba's typing
registries and dispatchers). Python's cycle collector runs every 700 new objects and traverses the
whole heap each time it has grown by a quarter: about 0.03 s of `judder validate` and 0.08 s of the
quarter car's first steps went to collections that found next to nothing. ``gc_deferred`` runs a
block without them and afterwards counts what it made as old, without a collection
(``gc.freeze()`` then ``gc.unfreeze()``: every object to the oldest generation, still collectable).
"""

from __future__ import annotations

import contextlib
import gc


@contextlib.contextmanager
def gc_deferred():
    """No cycle collection inside the block; the collector's previous state restored after it."""
    was = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        gc.freeze()          # a re-enabled collector would first traverse all the block made
        gc.unfreeze()
        if was:
            gc.enable()
