"""Designs: orthogonality, point counts, alpha choices."""

import math

import numpy as np
import pytest

from judder.doe.designs import (
    box_behnken,
    central_composite,
    fractional_factorial,
    full_factorial,
    latin_hypercube,
    make_design,
    orthogonal_alpha,
    plackett_burman,
    rotatable_alpha,
    term_orthogonality,
)
from judder.errors import ModelError


@pytest.mark.parametrize("k", [3, 6, 7, 11])
def test_plackett_burman_columns_orthogonal(k):
    d = plackett_burman(k)
    x = d.coded
    assert set(np.unique(x)) == {-1.0, 1.0}
    assert np.array_equal(x.T @ x, d.n_runs * np.eye(k))
    assert d.n_runs % 4 == 0 and d.n_runs > k


def test_plackett_burman_six_factors_in_eight_runs():
    assert plackett_burman(6).n_runs == 8  # paper J's screening


def test_full_and_fractional_factorial():
    f = full_factorial(4)
    assert f.n_runs == 16 and len({tuple(r) for r in f.coded}) == 16
    ff = fractional_factorial(["A", "B", "C", "D", "E"], generators="a b c d abcd")
    assert ff.n_runs == 16
    assert np.allclose(ff.coded[:, 4], np.prod(ff.coded[:, :4], axis=1))


def test_orthogonal_alpha_is_sqrt2_for_four_factors_one_centre():
    assert orthogonal_alpha(16, 4, 1) == pytest.approx(math.sqrt(2), abs=1e-12)
    d = central_composite(["DV1", "DV3", "DV4", "DV6"], alpha="orthogonal", center=1)
    assert d.alpha == pytest.approx(math.sqrt(2))
    assert "sqrt(2)" in d.note and "orthogonal" in d.note
    # the defining property: centred square columns orthogonal (not so for the rotatable alpha)
    assert term_orthogonality(d) < 1e-12
    assert term_orthogonality(central_composite(4, alpha="rotatable")) > 0.1


@pytest.mark.parametrize("k,n0", [(2, 1), (3, 2), (5, 4)])
def test_orthogonal_alpha_general(k, n0):
    d = central_composite(k, alpha="orthogonal", center=n0)
    assert term_orthogonality(d) < 1e-10


def test_ccd_point_counts_and_labels():
    d = central_composite(4, alpha=1.414, center=1)
    assert (d.count("factorial"), d.count("axial"), d.count("centre"), d.n_runs) == (16, 8, 1, 25)
    ax = d.coded[np.array(d.point_type) == "axial"]
    assert np.allclose(np.sort(np.abs(ax).max(axis=1)), 1.414)
    assert np.all(np.count_nonzero(ax, axis=1) == 1)
    assert d.alpha == 1.414 and "orthogonal value" in d.note
    c = d.coded[np.array(d.point_type) == "centre"]
    assert np.all(c == 0)
    assert central_composite(3, center=6).count("centre") == 6


def test_ccd_rotatable_faced_inscribed():
    assert central_composite(4, alpha="rotatable").alpha == pytest.approx(2.0)
    assert rotatable_alpha(8) == pytest.approx(8**0.25)
    fc = central_composite(3, face="faced")
    assert fc.alpha == 1.0 and np.abs(fc.coded).max() == 1.0
    ins = central_composite(3, alpha="rotatable", face="inscribed")
    ax = ins.coded[np.array(ins.point_type) == "axial"]
    fac = ins.coded[np.array(ins.point_type) == "factorial"]
    assert np.allclose(np.abs(ax).max(axis=1), 1.0)
    assert np.allclose(np.abs(fac), 1 / 8**0.25)


def test_ccd_with_fractional_cube():
    d = central_composite(5, generators="a b c d abcd", center=1)
    assert d.count("factorial") == 16 and d.n_runs == 16 + 10 + 1


def test_box_behnken():
    d = box_behnken(3, center=3)
    assert d.n_runs == 15 and d.count("centre") == 3
    edges = d.coded[np.array(d.point_type) == "edge"]
    assert np.all(np.count_nonzero(edges, axis=1) == 2)


def test_latin_hypercube_seeded_and_latin():
    a, b = latin_hypercube(3, 10, seed=4), latin_hypercube(3, 10, seed=4)
    assert np.array_equal(a.coded, b.coded)
    assert not np.array_equal(a.coded, latin_hypercube(3, 10, seed=5).coded)
    bins = np.floor((a.coded + 1) / 2 * 10).astype(int)
    for j in range(3):  # one point per stratum in every column
        assert sorted(bins[:, j]) == list(range(10))


def test_design_frames_and_errors():
    from judder.doe.factors import Factor

    fs = [Factor("A", ["a"], 60, 70), Factor("B", ["b"], 0.9, 1.1)]
    d = central_composite(fs, center=1)
    nat = d.to_natural(fs)
    assert list(nat.columns) == ["point_type", "A", "B"]
    assert nat["A"].max() == pytest.approx(65 + 5 * d.alpha)
    with pytest.raises(ModelError):
        make_design("nonsense", 3)
    with pytest.raises(ModelError):
        central_composite(3, alpha="wild")
