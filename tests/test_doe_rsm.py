"""Response surfaces: exact recovery, ANOVA arithmetic, PRESS, and paper J's Table 5 / Eq. 16."""

import numpy as np
import pytest
from scipy import stats

from judder.doe.designs import central_composite, full_factorial
from judder.doe.factors import Factor
from judder.doe.rsm import ResponseSurface
from judder.errors import ModelError

# Paper J Table 5: coded DV1, DV3, DV4, DV6 (axial points printed as +-1.414) and RMS acceleration.
TABLE5 = np.array(
    [
        [-1, -1, -1, -1, 3647.04],
        [-1, -1, -1, 1, 4214.09],
        [-1, -1, 1, -1, 3377.55],
        [-1, -1, 1, 1, 3197.29],
        [-1, 1, -1, -1, 3351.69],
        [-1, 1, -1, 1, 3787.10],
        [-1, 1, 1, -1, 3367.68],
        [-1, 1, 1, 1, 3144.66],
        [1, 1, 1, 1, 3670.40],
        [1, 1, 1, -1, 3752.88],
        [1, 1, -1, 1, 3365.58],
        [1, 1, -1, -1, 3391.41],
        [1, -1, 1, 1, 3661.68],
        [1, -1, 1, -1, 3758.09],
        [1, -1, -1, 1, 3527.54],
        [1, -1, -1, -1, 3596.51],
        [0, 0, 0, 0, 3238.86],
        [-1.414, 0, 0, 0, 3899.43],
        [1.414, 0, 0, 0, 3645.31],
        [0, -1.414, 0, 0, 3280.71],
        [0, 1.414, 0, 0, 3069.52],
        [0, 0, -1.414, 0, 3200.76],
        [0, 0, 1.414, 0, 3147.10],
        [0, 0, 0, -1.414, 3217.85],
        [0, 0, 0, 1.414, 3161.41],
    ]
)
NAMES = ["DV1", "DV3", "DV4", "DV6"]
# Eq. 16 as printed (strings: the number of digits printed matters)
EQ16 = {
    "Intercept": "3120",
    "DV1": "13.9",
    "DV3": "-72.4",
    "DV4": "-37.2",
    "DV6": "12.3",
    "DV1^2": "340",
    "DV3^2": "41.7",
    "DV4^2": "-8.9",
    "DV6^2": "49",
    "DV1*DV3": "26.3",
    "DV3*DV4": "64.4",
    "DV4*DV6": "-93.1",
    "DV1*DV4": "180",
    "DV3*DV6": "-7.3",
    "DV1*DV6": "-54.6",
}


def matches_printed(x: float, printed: str) -> bool:
    """x rounded to three significant figures, or to fewer where Eq. 16 prints fewer (-7.3, 49)."""
    digits = len(printed.lstrip("-").replace(".", "").lstrip("0"))
    sig = min(3, digits) if "." in printed else 3  # integers (3120, 340, 180, 49) at 3 s.f.
    return float(f"{x:.{sig}g}") == float(printed)


def test_paper_j_table5_reproduces_eq16_linear_and_interactions():
    rs = ResponseSurface("quadratic", factor_names=NAMES).fit(TABLE5[:, :4], TABLE5[:, 4])
    c = rs.coef_dict()
    for term in ["DV1", "DV3", "DV6", "DV1*DV3", "DV1*DV4", "DV1*DV6", "DV3*DV4", "DV3*DV6", "DV4*DV6"]:
        assert matches_printed(c[term], EQ16[term]), (term, c[term])
    assert (f"{c['DV1']:.3g}", f"{c['DV3']:.3g}", f"{c['DV1*DV4']:.3g}", f"{c['DV4*DV6']:.3g}") == (
        "13.9",
        "-72.4",
        "180",
        "-93.1",
    )
    # As printed, Table 5 does NOT give Eq. 16's DV4 (-51.3 vs -37.2) or squares: see the next test.
    assert f"{c['DV4']:.3g}" == "-51.3" and not matches_printed(c["DV1^2"], EQ16["DV1^2"])


def test_paper_j_run22_typo():
    """Run 22 (DV4 = -1.414) printed 3200.76; with 3000.76 every Eq. 16 coefficient and Table 6's sums of
    squares are reproduced, so the paper fitted 3000.76 and the table has a transcription slip."""
    y = TABLE5[:, 4].copy()
    y[21] = 3000.76
    rs = ResponseSurface("quadratic", factor_names=NAMES).fit(TABLE5[:, :4], y)
    c = rs.coef_dict()
    for term, v in EQ16.items():
        assert matches_printed(c[term], v), (term, c[term])
    a = {r["source"]: r for r in rs.anova()}
    assert f"{a['Model']['ss']:.3g}" == "1.88e+06" and f"{a['Residual']['ss']:.3g}" == "2.39e+05"
    assert f"{a['Total']['ss']:.3g}" == "2.12e+06"


def test_exact_quadratic_recovered():
    d = central_composite(3, alpha="rotatable", center=2)
    x = d.coded
    y = (
        5
        + 2 * x[:, 0]
        - 3 * x[:, 1]
        + 0.5 * x[:, 2]
        + 1.5 * x[:, 0] * x[:, 1]
        - 0.7 * x[:, 1] * x[:, 2]
        + 4 * x[:, 0] ** 2
        - 2 * x[:, 2] ** 2
    )
    rs = ResponseSurface("quadratic").fit(x, y)
    want = {
        "Intercept": 5,
        "A": 2,
        "B": -3,
        "C": 0.5,
        "A*B": 1.5,
        "A*C": 0,
        "B*C": -0.7,
        "A^2": 4,
        "B^2": 0,
        "C^2": -2,
    }
    got = rs.coef_dict()
    for k, v in want.items():
        assert got[k] == pytest.approx(v, abs=1e-10), k
    assert rs.predict([[0.3, -0.2, 0.9]])[0] == pytest.approx(
        5 + 0.6 + 0.6 + 0.45 - 0.09 + 0.126 + 0.36 - 1.62, abs=1e-10
    )
    assert rs.r2 == pytest.approx(1.0)


def test_anova_hand_computation_2x2():
    # 2^2 factorial (A fastest) y = 1, 3, 2, 6; linear model. By hand: bA = 1.5, bB = 1, mean 3,
    # SS_A = 4*1.5^2 = 9, SS_B = 4, SS_total = 14, residual = AB interaction = 4*0.5^2 = 1.
    d = full_factorial(2)
    rs = ResponseSurface("linear").fit(d.coded, [1, 3, 2, 6])
    a = {r["source"]: r for r in rs.anova()}
    assert a["A"]["ss"] == pytest.approx(9) and a["B"]["ss"] == pytest.approx(4)
    assert a["Model"]["ss"] == pytest.approx(13) and a["Model"]["df"] == 2
    assert a["Residual"]["ss"] == pytest.approx(1) and a["Residual"]["df"] == 1
    assert a["Total"]["ss"] == pytest.approx(14) and a["Total"]["df"] == 3
    assert a["A"]["f"] == pytest.approx(9) and a["A"]["p"] == pytest.approx(stats.f.sf(9, 1, 1))
    assert a["Model"]["f"] == pytest.approx(6.5)
    assert "Lack of fit" not in a


def test_anova_adds_up_on_orthogonal_ccd():
    rng = np.random.default_rng(1)
    d = central_composite(4, alpha="orthogonal", center=1)
    y = rng.normal(size=d.n_runs) + d.coded @ [1, 2, 0, -1] + d.coded[:, 0] ** 2
    rs = ResponseSurface("quadratic").fit(d.coded, y)
    a = rs.anova()
    model, resid, total = a[0], a[-2], a[-1]
    assert model["ss"] + resid["ss"] == pytest.approx(total["ss"])
    assert model["df"] + resid["df"] == total["df"]
    assert sum(r["ss"] for r in a[1:-2]) == pytest.approx(model["ss"])  # orthogonal: terms add up


def test_predicted_r2_matches_leave_one_out():
    rng = np.random.default_rng(7)
    d = central_composite(3, alpha="rotatable", center=3)
    x = d.coded
    y = 2 + x[:, 0] - x[:, 1] * x[:, 2] + 0.8 * x[:, 1] ** 2 + 0.3 * rng.normal(size=len(x))
    rs = ResponseSurface("quadratic").fit(x, y)
    press = 0.0
    for i in range(len(y)):
        m = np.ones(len(y), bool)
        m[i] = False
        r_i = ResponseSurface("quadratic").fit(x[m], y[m])
        press += (y[i] - r_i.predict(x[i : i + 1])[0]) ** 2
    assert rs.press == pytest.approx(press, rel=1e-9)
    assert rs.r2_pred == pytest.approx(1 - press / np.sum((y - y.mean()) ** 2), rel=1e-9)
    # replicated centre points: lack of fit and pure error appear
    src = [r["source"] for r in rs.anova()]
    assert "Lack of fit" in src and "Pure error" in src


def test_no_replicates_note_and_natural_units_and_terms():
    fs = [Factor("A", ["a"], 60, 70), Factor("B", ["b"], 0.9, 1.1)]
    d = central_composite(fs, center=1)
    nat = d.to_natural(fs)[["A", "B"]].to_numpy()
    y = 1 + d.coded[:, 0] + 2 * d.coded[:, 0] * d.coded[:, 1]
    rs = ResponseSurface(["A", "A*B"], factors=fs).fit(nat, y, coded=False)
    assert rs.coef_dict() == {"Intercept": pytest.approx(1), "A": pytest.approx(1), "A*B": pytest.approx(2)}
    assert rs.predict([[70, 1.1]], coded=False)[0] == pytest.approx(4)
    assert any("No replicated points" in n for n in rs.notes())
    s = rs.summary()
    import json

    json.dumps(s)
    with pytest.raises(ModelError):
        ResponseSurface("quadratic").fit(d.coded[:4], y[:4])


def test_contour_and_surface_plots(tmp_path):
    from judder.doe.plots import contour_plot, surface_plot

    d = central_composite(2)
    rs = ResponseSurface("quadratic").fit(d.coded, d.coded[:, 0] ** 2 + d.coded[:, 1])
    p = contour_plot(rs, tmp_path / "c.png")
    q = surface_plot(rs, tmp_path / "s.png")
    assert p.read_bytes()[:4] == b"\x89PNG" and q.stat().st_size > 1000
    assert not list(tmp_path.glob(".*"))  # no temp files left
