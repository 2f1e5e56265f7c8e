"""Response surfaces: least squares polynomials in coded units, with an engineering ANOVA table.

Terms are tuples of factor indices: ``(0,)`` linear A, ``(0, 1)`` interaction A*B, ``(0, 0)`` A^2.
The ANOVA rows per term use the *adjusted* (Type III, "Adj SS") sums of squares that Design-Expert
and Minitab print; they add up to the model SS only when the term columns are orthogonal
(e.g. a CCD with orthogonal alpha), while Model + Residual = Total always holds.

The fit and its statistics are statsmodels' (``OLS(...).fit()``: coefficients, ``bse``, ``tvalues``,
``pvalues``, ``rsquared(_adj)``, the model F test, and ``get_influence()`` for leverage and PRESS).
Own code is only what statsmodels does not give for a plain design matrix: the per-term adjusted SS
(``anova_lm`` needs a patsy formula; a one-df term's adjusted SS is b^2 / (X'X)^-1_ii, its F the
square of its t), lack of fit against pure error, and the saturated and deterministic cases.
"""

from __future__ import annotations

import itertools
import math
import warnings
from typing import Sequence

import numpy as np
from scipy import stats

from judder.errors import ModelError

MODELS = ("linear", "interaction", "quadratic")


def model_terms(model: str, k: int) -> list[tuple[int, ...]]:
    if model not in MODELS:
        raise ModelError(f"unknown model {model!r}; use one of {', '.join(MODELS)} or a list of terms")
    terms: list[tuple[int, ...]] = [(i,) for i in range(k)]
    if model in ("interaction", "quadratic"):
        terms += list(itertools.combinations(range(k), 2))
    if model == "quadratic":
        terms += [(i, i) for i in range(k)]
    return terms


def term_name(term: tuple[int, ...], names: Sequence[str]) -> str:
    if len(term) == 2 and term[0] == term[1]:
        return f"{names[term[0]]}^2"
    return "*".join(names[i] for i in term)


def parse_term(text: str, names: Sequence[str]) -> tuple[int, ...]:
    """'A', 'A*B', 'A^2' (or 'A*A') -> index tuple."""
    t = text.replace(" ", "")
    try:
        if t.endswith("^2"):
            i = names.index(t[:-2])
            return (i, i)
        return tuple(sorted(names.index(p) for p in t.split("*")))
    except ValueError:
        raise ModelError(f"term {text!r} names a factor not in {list(names)}") from None


def model_matrix(X: np.ndarray, terms: Sequence[tuple[int, ...]]) -> np.ndarray:
    X = np.atleast_2d(np.asarray(X, dtype=float))
    cols = [np.ones(len(X))] + [np.prod(X[:, list(t)], axis=1) for t in terms]
    return np.column_stack(cols)


class ResponseSurface:
    """``ResponseSurface(model='quadratic').fit(X, y)`` with X in coded units (or natural units with
    ``factors=`` and ``coded=False``). ``model`` may be a list of terms such as ['A', 'B', 'A*B']."""

    def __init__(self, model="quadratic", factor_names: Sequence[str] | None = None, factors=None):
        self.model = model
        self.factors = list(factors) if factors is not None else None
        self.factor_names = (
            list(factor_names) if factor_names else ([f.name for f in self.factors] if self.factors else None)
        )
        self._fitted = False

    # --- fitting ------------------------------------------------------------------------------
    def _coded(self, X, coded: bool) -> np.ndarray:
        if hasattr(X, "columns"):
            if self.factor_names is None:
                self.factor_names = [str(c) for c in X.columns]
            X = X[self.factor_names].to_numpy(dtype=float)
        X = np.atleast_2d(np.asarray(X, dtype=float))
        if not coded:
            if self.factors is None:
                raise ModelError("natural units need the factors (pass factors=...) to code them")
            from judder.doe.factors import to_coded

            X = to_coded(X, self.factors)
        return X

    def fit(self, X, y, coded: bool = True) -> "ResponseSurface":
        Xc = self._coded(X, coded)
        y = np.asarray(y, dtype=float).ravel()
        n, k = Xc.shape
        if len(y) != n:
            raise ModelError(f"{n} design rows but {len(y)} responses")
        if not np.all(np.isfinite(y)):
            raise ModelError("responses contain NaN or inf (failed runs must be left out)")
        if self.factor_names is None:
            self.factor_names = [chr(65 + i) for i in range(k)]
        if len(self.factor_names) != k:
            raise ModelError(f"{k} columns but factor names {self.factor_names}")
        if isinstance(self.model, str):
            self.terms = model_terms(self.model, k)
        else:
            self.terms = [
                parse_term(t, self.factor_names) if isinstance(t, str) else tuple(t) for t in self.model
            ]
        M = model_matrix(Xc, self.terms)
        p = M.shape[1]
        if n < p:
            raise ModelError(
                f"{len(self.terms)} terms + intercept need at least {p} runs, the design has {n}"
            )
        if np.linalg.matrix_rank(M) < p:
            raise ModelError("the design cannot estimate every term of the model (aliased terms)")
        self.X, self.y, self.M = Xc, y, M
        from statsmodels.regression.linear_model import OLS  # 1-4 s to import: only when fitting

        # QR, not the default pinv: M has full rank (checked above), and QR keeps the fit's rounding
        # at the level of the hand-written fit it replaced (same printed numbers)
        self.result = OLS(y, M, hasconst=True).fit(method="qr")
        self.coef_ = np.asarray(self.result.params)
        self._stats()
        self._fitted = True
        return self

    def _stats(self) -> None:
        r, n, p = self.result, len(self.y), self.M.shape[1]
        self.df_resid = n - p
        self.df_model = p - 1
        self.resid_ = np.asarray(r.resid)
        self.ss_total = float(r.centered_tss)
        self.ss_resid = float(r.ssr)
        self.ms_resid = float(r.mse_resid) if self.df_resid > 0 else float("nan")
        # (X'X)^-1 without the error variance: defined also for a saturated model
        self._xtx_inv_diag = np.diag(np.asarray(r.normalized_cov_params))
        saturated = self.df_resid == 0
        with warnings.catch_warnings(), np.errstate(divide="ignore", invalid="ignore"):
            warnings.simplefilter("ignore", RuntimeWarning)  # statsmodels divides by df_resid = 0
            infl = r.get_influence()
            self.leverage_ = np.asarray(infl.hat_matrix_diag)
            saturated = saturated or bool(np.any(self.leverage_ > 1 - 1e-10))
            self.press = float("inf") if saturated else float(np.sum(np.asarray(infl.resid_press) ** 2))
            ok = self.df_resid > 0 and self.ss_total > 0
            self.r2 = float(r.rsquared) if self.ss_total > 0 else float("nan")
            self.r2_adj = float(r.rsquared_adj) if ok else float("nan")
            self.se_ = np.asarray(r.bse) if self.df_resid > 0 else np.full(p, np.nan)
            self._t = np.asarray(r.tvalues) if self.df_resid > 0 else np.full(p, np.nan)
            self._p = np.asarray(r.pvalues) if self.df_resid > 0 else np.full(p, np.nan)
            model_test = (float(r.fvalue), float(r.f_pvalue)) if ok and self.ms_resid > 0 else (None, None)
        self._model_f = model_test
        self.r2_pred = (
            1.0 - self.press / self.ss_total
            if self.ss_total > 0 and math.isfinite(self.press)
            else float("nan")
        )

    def _check(self):
        if not self._fitted:
            raise ModelError("the response surface has not been fitted yet")

    # --- use ------------------------------------------------------------------------------------
    def predict(self, X, coded: bool = True) -> np.ndarray:
        self._check()
        return model_matrix(self._coded(X, coded), self.terms) @ self.coef_

    def gradient(self, x) -> np.ndarray:
        """d y / d x at one coded point (for the optimiser)."""
        x = np.asarray(x, dtype=float)
        g = np.zeros_like(x)
        for b, t in zip(self.coef_[1:], self.terms, strict=True):
            for pos, i in enumerate(t):
                rest = [t[j] for j in range(len(t)) if j != pos]
                g[i] += b * float(np.prod(x[rest]))
        return g

    @property
    def term_names(self) -> list[str]:
        return [term_name(t, self.factor_names) for t in self.terms]

    def coefficients(self) -> list[dict]:
        self._check()
        out = []
        for i, name in enumerate(["Intercept"] + self.term_names):
            b, se = float(self.coef_[i]), float(self.se_[i])
            t = float(self._t[i]) if se > 0 else None
            pv = float(self._p[i]) if t is not None else None
            out.append({"term": name, "coef": b, "se": se if math.isfinite(se) else None, "t": t, "p": pv})
        return out

    def coef_dict(self) -> dict[str, float]:
        self._check()
        return dict(zip(["Intercept"] + self.term_names, map(float, self.coef_), strict=True))

    def _pure_error(self):
        groups: dict[tuple, list[float]] = {}
        for row, yi in zip(np.round(self.X, 9), self.y, strict=True):
            groups.setdefault(tuple(row), []).append(yi)
        ss = sum(float(np.sum((np.array(v) - np.mean(v)) ** 2)) for v in groups.values())
        df = sum(len(v) - 1 for v in groups.values())
        return ss, df

    def anova(self) -> list[dict]:
        """Rows: Model, each term, Residual, [Lack of fit, Pure error], Total (SS, df, MS, F, p)."""
        self._check()
        rows = []
        dfe = self.df_resid
        ss_model = self.ss_total - self.ss_resid

        def row(source, ss, df):
            ms = ss / df if df > 0 else None
            return {"source": source, "ss": float(ss), "df": int(df), "ms": ms, "f": None, "p": None}

        model = row("Model", ss_model, self.df_model)
        model["f"], model["p"] = self._model_f
        rows.append(model)
        for i, name in enumerate(self.term_names, start=1):
            term = row(name, self.coef_[i] ** 2 / self._xtx_inv_diag[i], 1)  # adjusted SS
            if self.se_[i] > 0:  # a one-df term's F is its t squared, same p
                term["f"], term["p"] = float(self._t[i] ** 2), float(self._p[i])
            rows.append(term)
        rows.append(row("Residual", self.ss_resid, dfe))
        ss_pe, df_pe = self._pure_error()
        df_lof = dfe - df_pe
        if df_pe > 0 and df_lof > 0:
            ms_pe = ss_pe / df_pe
            lof = row("Lack of fit", self.ss_resid - ss_pe, df_lof)
            if ms_pe > 0:
                lof["f"] = lof["ms"] / ms_pe
                lof["p"] = float(stats.f.sf(lof["f"], df_lof, df_pe))
            rows.append(lof)
            rows.append(row("Pure error", ss_pe, df_pe))
        rows.append(row("Total", self.ss_total, len(self.y) - 1))
        return rows

    def notes(self) -> list[str]:
        self._check()
        notes = []
        ss_pe, df_pe = self._pure_error()
        if df_pe == 0:
            notes.append(
                "No replicated points: lack of fit cannot be separated from pure error. A deterministic "
                "simulator has no pure error (repeating a run gives the same response), so the residual "
                "is all lack of fit and F/p values are indicative only."
            )
        elif ss_pe == 0:
            notes.append(
                "Replicated points give identical responses (deterministic evaluator): pure error is zero "
                "and the lack-of-fit F test is undefined."
            )
        if self.df_resid == 0:
            notes.append("Saturated model: no residual degrees of freedom, no F tests and no PRESS.")
        return notes

    def stats(self) -> dict:
        self._check()
        s = math.sqrt(self.ms_resid) if self.df_resid > 0 else None
        return {
            "n": len(self.y),
            "p": self.M.shape[1],
            "df_resid": self.df_resid,
            "std_dev": s,
            "mean": float(self.y.mean()),
            "r2": self.r2,
            "r2_adj": self.r2_adj,
            "r2_pred": self.r2_pred,
            "press": self.press,
        }

    def summary(self) -> dict:
        """Everything as plain JSON-able types."""

        def clean(v):
            if isinstance(v, float) and not math.isfinite(v):
                return None
            return v

        st = {k: clean(v) for k, v in self.stats().items()}
        anova = [{k: clean(v) for k, v in r.items()} for r in self.anova()]
        return {
            "model": self.model if isinstance(self.model, str) else list(self.term_names),
            "factors": self.factor_names,
            "units": "coded",
            "coefficients": self.coefficients(),
            "anova": anova,
            "statistics": st,
            "notes": self.notes(),
        }

    def equation(self, digits: int = 4) -> str:
        parts = [f"{self.coef_[0]:.{digits}g}"]
        for b, name in zip(self.coef_[1:], self.term_names, strict=True):
            parts.append(f"{'-' if b < 0 else '+'} {abs(b):.{digits}g}*{name}")
        return "y = " + " ".join(parts)

    def text(self) -> str:
        """ANOVA and coefficients as an engineering tool prints them."""

        def f(v, fmt):
            return "" if v is None or (isinstance(v, float) and not math.isfinite(v)) else format(v, fmt)

        kind = self.model if isinstance(self.model, str) else "custom"
        lines = [
            f"Response surface ({kind} model, coded units)",
            "",
            f"{'Source':<14}{'SS':>14}{'df':>5}{'MS':>14}{'F':>10}{'p':>10}",
        ]
        for r in self.anova():
            lines.append(
                f"{r['source']:<14}{r['ss']:>14.6g}{r['df']:>5d}{f(r['ms'], '14.6g'):>14}"
                f"{f(r['f'], '10.4g'):>10}{f(r['p'], '10.4f'):>10}"
            )
        st = self.stats()
        lines += [
            "",
            f"R^2 = {f(st['r2'], '.4f')}   adj R^2 = {f(st['r2_adj'], '.4f')}   "
            f"pred R^2 = {f(st['r2_pred'], '.4f')}   PRESS = {f(st['press'], '.6g')}",
            "",
            f"{'Term':<14}{'Coef':>14}{'SE':>12}{'t':>10}{'p':>10}",
        ]
        for c in self.coefficients():
            lines.append(
                f"{c['term']:<14}{c['coef']:>14.6g}{f(c['se'], '12.4g'):>12}{f(c['t'], '10.4g'):>10}"
                f"{f(c['p'], '10.4f'):>10}"
            )
        lines += [""] + [f"note: {n}" for n in self.notes()]
        return "\n".join(lines)
