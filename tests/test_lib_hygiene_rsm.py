"""The response surface's statistics against statsmodels' formula interface and ANOVA (an oracle
independent of the array path rsm.py takes), and screening's effects against a direct OLS."""

import numpy as np
import pandas as pd
import statsmodels.formula.api as smf
from statsmodels.stats.anova import anova_lm
from test_doe_rsm import NAMES, TABLE5

from judder.doe.rsm import ResponseSurface
from judder.doe.screening import main_effects

FORMULA_TERMS = {f"{a}*{b}": f"{a}:{b}" for i, a in enumerate(NAMES) for b in NAMES[i + 1:]}
FORMULA_TERMS |= {f"{a}^2": f"I({a} ** 2)" for a in NAMES} | {a: a for a in NAMES}


def _oracle():
    df = pd.DataFrame(TABLE5, columns=NAMES + ["y"])
    fit = smf.ols("y ~ " + " + ".join(FORMULA_TERMS.values()), df).fit()
    return fit, anova_lm(fit, typ=3)


def test_anova_and_coefficients_match_statsmodels_type3():
    rs = ResponseSurface("quadratic", factor_names=NAMES).fit(TABLE5[:, :4], TABLE5[:, 4])
    fit, table = _oracle()
    rows = {r["source"]: r for r in rs.anova()}
    for ours, theirs in FORMULA_TERMS.items():
        assert np.isclose(rows[ours]["ss"], table.loc[theirs, "sum_sq"], rtol=1e-10)
        assert np.isclose(rows[ours]["f"], table.loc[theirs, "F"], rtol=1e-10)
        assert np.isclose(rows[ours]["p"], table.loc[theirs, "PR(>F)"], rtol=1e-9)
    assert np.isclose(rows["Residual"]["ss"], table.loc["Residual", "sum_sq"], rtol=1e-12)
    assert np.isclose(rows["Model"]["f"], fit.fvalue, rtol=1e-10)
    assert np.isclose(rows["Model"]["p"], fit.f_pvalue, rtol=1e-9)
    coefs = {c["term"]: c for c in rs.coefficients()}
    for ours, theirs in FORMULA_TERMS.items():
        assert np.isclose(coefs[ours]["coef"], fit.params[theirs], rtol=1e-10)
        assert np.isclose(coefs[ours]["se"], fit.bse[theirs], rtol=1e-10)
        assert np.isclose(coefs[ours]["p"], fit.pvalues[theirs], rtol=1e-9)
    st = rs.stats()
    assert np.isclose(st["r2"], fit.rsquared, rtol=1e-12)
    assert np.isclose(st["r2_adj"], fit.rsquared_adj, rtol=1e-12)
    # PRESS from explicit leave-one-out refits, not from the hat matrix
    loo = []
    for i in range(len(TABLE5)):
        keep = np.arange(len(TABLE5)) != i
        r = ResponseSurface("quadratic", factor_names=NAMES).fit(TABLE5[keep, :4], TABLE5[keep, 4])
        loo.append(TABLE5[i, 4] - r.predict(TABLE5[i:i + 1, :4])[0])
    assert np.isclose(st["press"], float(np.sum(np.square(loo))), rtol=1e-9)
    assert np.allclose(rs.leverage_, fit.get_influence().hat_matrix_diag, rtol=1e-10)


def test_saturated_and_replicated_cases():
    X = np.array([[-1, -1], [1, -1], [-1, 1], [1, 1]], float)
    rs = ResponseSurface("interaction").fit(X, [1.0, 2.0, 4.0, 3.5])
    st = rs.stats()
    assert st["df_resid"] == 0 and st["press"] == float("inf") and st["std_dev"] is None
    assert all(c["se"] is None and c["p"] is None for c in rs.coefficients())
    assert [r["f"] for r in rs.anova()] == [None] * 6            # no error: no F tests
    assert np.isclose(rs.anova()[3]["ss"], 4 * 0.375**2)  # AB: b = (1 - 2 - 4 + 3.5) / 4 = -0.375
    # replicated centre: lack of fit against pure error, own code (statsmodels has no such test)
    Xr = np.vstack([X, np.zeros((3, 2))])
    yr = np.array([1.0, 2.0, 4.0, 3.5, 3.0, 2.0, 2.5])
    rows = {r["source"]: r for r in ResponseSurface("linear").fit(Xr, yr).anova()}
    assert rows["Pure error"]["df"] == 2 and np.isclose(rows["Pure error"]["ss"], 0.5)
    assert np.isclose(rows["Lack of fit"]["ss"] + rows["Pure error"]["ss"], rows["Residual"]["ss"])


def test_screening_effects_are_twice_the_ols_coefficients():
    rng = np.random.default_rng(1)
    X = rng.choice([-1.0, 1.0], size=(12, 4))
    y = X @ [3.0, -2.0, 0.5, 0.0] + rng.normal(0, 0.3, 12)
    eff = main_effects(X, y)
    fit = smf.ols("y ~ a + b + c + d", pd.DataFrame(np.column_stack([X, y]), columns=list("abcdy"))).fit()
    assert np.allclose(eff.effects, 2 * fit.params[1:].to_numpy(), rtol=1e-12)
    assert np.allclose(eff.se, 2 * fit.bse[1:].to_numpy(), rtol=1e-12)
    assert np.allclose(eff.p, fit.pvalues[1:].to_numpy(), rtol=1e-10)
