"""The Jacobian's column colouring (issue 19 made it one table lookup per column): the same colours
as the greedy test per colour it replaced, on the shipped car and on random patterns."""

import numpy as np
import pytest

from judder.mbs.compile import _colour


def _colour_per_colour_test(pattern):
    """The previous implementation, kept as the reference: a row mask per colour, tested in turn."""
    n = pattern.shape[0]
    rows_of = [np.flatnonzero(pattern[:, j]) for j in range(n)]
    colour = -np.ones(n, dtype=np.int64)
    used_rows = []
    for j in np.argsort([-len(r) for r in rows_of], kind="stable"):
        for c, mask in enumerate(used_rows):
            if not mask[rows_of[j]].any():
                colour[j] = c
                mask[rows_of[j]] = True
                break
        else:
            m = np.zeros(n, dtype=bool)
            m[rows_of[j]] = True
            used_rows.append(m)
            colour[j] = len(used_rows) - 1
    return colour


def _check(pattern):
    cptr, cidx, rptr, ridx = _colour(pattern)
    ref = _colour_per_colour_test(pattern)
    got = np.empty_like(ref)
    for c in range(len(cptr) - 1):
        got[cidx[cptr[c]:cptr[c + 1]]] = c
    assert np.array_equal(got, ref)
    for c in range(len(cptr) - 1):        # and a valid colouring: no shared row within a colour
        cols = cidx[cptr[c]:cptr[c + 1]]
        assert (pattern[:, cols].sum(axis=1) <= 1).all()
    assert np.array_equal(ridx, np.concatenate([np.flatnonzero(pattern[:, j]) for j in range(len(ref))]))


@pytest.mark.parametrize("seed,n,density", [(0, 40, 0.05), (1, 200, 0.02), (2, 120, 0.3), (3, 30, 0.0)])
def test_random_patterns_get_the_reference_colours(seed, n, density):
    rng = np.random.default_rng(seed)
    pat = rng.random((n, n)) < density
    pat[np.arange(n), np.arange(n)] = seed != 3      # seed 3: empty columns (no rows at all)
    _check(pat)


def test_more_than_sixteen_colours_grow_the_table():
    pat = np.ones((40, 40), dtype=bool)              # dense: every column its own colour
    cptr, _, _, _ = _colour(pat)
    assert len(cptr) - 1 == 40
    _check(pat)


def test_the_car_pattern_gets_the_reference_colours():
    from judder.mbs.compile import compile_model
    from judder.model.load import load_model
    from judder.vehicle.car import default_car_path
    cm = compile_model(load_model(default_car_path()))
    _check(cm.pattern)
