"""Screening: main effects of two-level designs, their ranking, Pareto and half-normal plots.

An effect is the mean response at the high level minus the mean at the low level (= twice the
coded regression coefficient). A screening design such as Plackett-Burman leaves few or no degrees
of freedom for error, so significance uses Lenth's (1989) pseudo standard error:

    s0  = 1.5 * median |c_i|
    PSE = 1.5 * median{ |c_i| : |c_i| < 2.5 s0 }
    ME  = t(0.975; m/3) * PSE                     (margin of error, individual 95 %)
    SME = t(gamma; m/3) * PSE, gamma = (1 + 0.95^(1/m)) / 2   (simultaneous margin)
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Sequence

import numpy as np
from scipy import stats

from judder.doe.plots import new_figure, save_figure
from judder.errors import ModelError


@dataclass
class Lenth:
    pse: float
    s0: float
    me: float
    sme: float
    df: float

    def to_dict(self) -> dict:
        return {"pse": self.pse, "s0": self.s0, "me": self.me, "sme": self.sme, "df": self.df}


def lenth(effects: Sequence[float], level: float = 0.95) -> Lenth:
    """Lenth's pseudo standard error and margins for a set of m effects (contrasts)."""
    c = np.abs(np.asarray(effects, dtype=float))
    m = len(c)
    if m < 2:
        raise ModelError("Lenth's method needs at least two effects")
    s0 = 1.5 * float(np.median(c))
    trimmed = c[c < 2.5 * s0]
    pse = 1.5 * float(np.median(trimmed)) if len(trimmed) else s0
    d = m / 3.0
    me = float(stats.t.ppf(0.5 + level / 2, d)) * pse
    gamma = 0.5 * (1.0 + level ** (1.0 / m))
    sme = float(stats.t.ppf(gamma, d)) * pse
    return Lenth(pse=pse, s0=s0, me=me, sme=sme, df=d)


@dataclass
class Effects:
    names: list[str]
    effects: np.ndarray
    df_error: int
    lenth: Lenth
    se: np.ndarray | None = None
    p: np.ndarray | None = None
    notes: list[str] = field(default_factory=list)

    def ranking(self) -> list[str]:
        """Factor names from largest to smallest |effect| (paper J: DV4 > DV3 > DV1 > ...)."""
        return [self.names[i] for i in np.argsort(-np.abs(self.effects), kind="stable")]

    def to_dict(self) -> dict:
        rows = []
        for i, n in enumerate(self.names):
            rows.append(
                {
                    "factor": n,
                    "effect": float(self.effects[i]),
                    "se": None if self.se is None else float(self.se[i]),
                    "p": None if self.p is None else float(self.p[i]),
                    "active_lenth": bool(abs(self.effects[i]) > self.lenth.me),
                }
            )
        return {
            "effects": rows,
            "ranking": self.ranking(),
            "df_error": self.df_error,
            "lenth": self.lenth.to_dict(),
            "notes": self.notes,
        }


def main_effects(X, y, names: Sequence[str] | None = None) -> Effects:
    """Main effects from a two-level design in coded units (rows at +-1; other rows are ignored)."""
    X = np.atleast_2d(np.asarray(X, dtype=float))
    y = np.asarray(y, dtype=float).ravel()
    names = list(names) if names is not None else [chr(65 + i) for i in range(X.shape[1])]
    keep = np.all(np.isclose(np.abs(X), 1.0), axis=1)
    notes = []
    if not np.all(keep):
        notes.append(f"{int(np.sum(~keep))} runs not at +-1 (axial/centre) left out of the effects")
    X, y = X[keep], y[keep]
    n, k = X.shape
    if n < k + 1:
        raise ModelError(f"{k} main effects need at least {k + 1} two-level runs, got {n}")
    M = np.column_stack([np.ones(n), X])
    from statsmodels.regression.linear_model import OLS  # slow to import: only when screening

    fit = OLS(y, M, hasconst=True).fit()
    effects = 2.0 * np.asarray(fit.params)[1:]
    df_err = n - k - 1
    se = p = None
    if df_err > 0:
        with np.errstate(divide="ignore", invalid="ignore"):  # an exact fit has zero standard errors
            se = 2.0 * np.asarray(fit.bse)[1:]
            p = np.asarray(fit.pvalues)[1:]
        notes.append(f"{df_err} df left for error: p values use it; Lenth's margins shown as well")
    else:
        notes.append("no error degrees of freedom: significance from Lenth's pseudo standard error")
    return Effects(
        names=names, effects=effects, df_error=df_err, lenth=lenth(effects), se=se, p=p, notes=notes
    )


def pareto_figure(eff: Effects, response: str = "response"):
    order = np.argsort(np.abs(eff.effects))  # biggest at the top of a horizontal bar chart
    fig = new_figure(6.0, 0.45 * len(order) + 1.6)
    ax = fig.add_subplot()
    vals = np.abs(eff.effects[order])
    colors = ["tab:red" if e > 0 else "tab:blue" for e in eff.effects[order]]
    ax.barh([eff.names[i] for i in order], vals, color=colors)
    ax.axvline(eff.lenth.me, color="k", ls="--", lw=1, label=f"ME = {eff.lenth.me:.4g}")
    ax.axvline(eff.lenth.sme, color="k", ls=":", lw=1, label=f"SME = {eff.lenth.sme:.4g}")
    ax.set_xlabel(f"|effect| on {response} (red +, blue -)")
    ax.set_title(f"Pareto of effects (Lenth PSE = {eff.lenth.pse:.4g})")
    ax.legend(loc="lower right", fontsize=8)
    return fig


def half_normal_figure(eff: Effects, response: str = "response"):
    a = np.abs(eff.effects)
    order = np.argsort(a)
    m = len(a)
    q = stats.norm.ppf(0.5 + 0.5 * (np.arange(1, m + 1) - 0.5) / m)
    fig = new_figure(5.6, 4.4)
    ax = fig.add_subplot()
    ax.plot(a[order], q, "o")
    for xi, qi, i in zip(a[order], q, order, strict=True):
        ax.annotate(eff.names[i], (xi, qi), textcoords="offset points", xytext=(4, 2), fontsize=8)
    xs = np.linspace(0, max(a.max(), eff.lenth.me) * 1.05, 2)
    ax.plot(xs, xs / eff.lenth.pse if eff.lenth.pse > 0 else xs * 0, "k--", lw=1, label="PSE line")
    ax.axvline(eff.lenth.me, color="grey", ls=":", lw=1, label="ME")
    ax.set_xlabel(f"|effect| on {response}")
    ax.set_ylabel("half-normal quantile")
    ax.set_title("Half-normal plot of effects")
    ax.legend(fontsize=8)
    return fig


def pareto_chart(eff: Effects, path, response: str = "response"):
    return save_figure(pareto_figure(eff, response), path)


def half_normal_plot(eff: Effects, path, response: str = "response"):
    return save_figure(half_normal_figure(eff, response), path)
