"""Screening: effects, ranking, Lenth's PSE, plots."""

import numpy as np
import pytest
from scipy import stats

from judder.doe.designs import plackett_burman
from judder.doe.screening import half_normal_plot, lenth, main_effects, pareto_chart


def test_lenth_hand_example():
    # |c| = 10, 8, 1, 0.5, 1.5, 2, 0.3: median 1.5 -> s0 = 2.25; keep |c| < 5.625 -> {1, .5, 1.5, 2, .3},
    # median 1 -> PSE = 1.5. d = 7/3.
    L = lenth([10, -8, 1, 0.5, -1.5, 2, 0.3])
    assert L.s0 == pytest.approx(2.25) and L.pse == pytest.approx(1.5)
    assert L.me == pytest.approx(stats.t.ppf(0.975, 7 / 3) * 1.5)
    assert L.sme == pytest.approx(stats.t.ppf((1 + 0.95 ** (1 / 7)) / 2, 7 / 3) * 1.5)
    assert L.sme > L.me


def test_main_effects_ranking_on_plackett_burman(tmp_path):
    names = ["DV1", "DV2", "DV3", "DV4", "DV5", "DV6"]
    d = plackett_burman(names)
    x = d.coded
    true = np.array([60.0, 10.0, -90.0, 150.0, 3.0, -30.0])  # effects (2 x coefficients)
    y = 3200 + x @ (true / 2)
    eff = main_effects(x, y, names)
    assert np.allclose(eff.effects, true)
    assert eff.ranking() == ["DV4", "DV3", "DV1", "DV6", "DV2", "DV5"]  # paper J's order
    assert eff.df_error == 1
    p1 = pareto_chart(eff, tmp_path / "pareto.png")
    p2 = half_normal_plot(eff, tmp_path / "hn.png")
    assert p1.read_bytes()[:4] == b"\x89PNG" and p2.stat().st_size > 1000
    d2 = eff.to_dict()
    assert d2["ranking"][0] == "DV4" and d2["lenth"]["pse"] > 0


def test_main_effects_saturated_uses_lenth():
    d = plackett_burman(7)
    y = 10 + 3 * d.coded[:, 0] + 0.1 * d.coded[:, 3]
    eff = main_effects(d.coded, y)
    assert eff.df_error == 0 and eff.p is None
    assert any("Lenth" in n for n in eff.notes)
    assert eff.effects[0] > eff.lenth.me  # the one active factor stands out
