"""What the features can tell about the parameters: confidence at the optimum from the Jacobian and
global sensitivity (Morris elementary effects, SALib). docs/analysis.md, "Model updating".

Confidence. With ``r(x)`` the ``m`` weighted residuals (tolerance units) and ``J`` their Jacobian
in coded parameters ``x`` (-1 at the low bound, +1 at the high) at the optimum, the residual
variance is ``s^2 = |r|^2 / (m - p)`` and the covariance of the estimate ``C = s^2 (J^T J)^-1``
(Gauss-Newton linearisation; natural units: times the half-ranges). The interval is Student's
``t_{(1+c)/2, m-p} sqrt(C_jj)``. A parameter is *identified* when that interval is at most
``max_interval`` of the span between its bounds. One the features do not depend on has a
(near-)zero Jacobian column: it is left out of the inversion (its interval is infinite) and
reported "not identified: the features do not depend on it"; two parameters the features see only
in one combination show as a wide interval and a correlation near +-1.
"""

from __future__ import annotations

import numpy as np

INSENSITIVE = 1e-6     # a Jacobian column below this fraction of the largest column: no dependence
WEAK = 1e-3            # ... below this: "hardly depends" (said with the interval when that is too wide)


def confidence(J: np.ndarray, r: np.ndarray, names: list[str], half_ranges, max_interval: float = 0.25,
               confidence: float = 0.95) -> dict:
    """Per parameter: standard error and interval (coded and natural), identified or not and why;
    the correlation matrix of the identified ones; the residual variance."""
    from scipy.stats import t as student
    J, r = np.asarray(J, float), np.asarray(r, float)
    m, p = J.shape
    hr = np.asarray(half_ranges, float)
    norms = np.linalg.norm(J, axis=0)
    top = float(norms.max()) if norms.size else 0.0
    sens = norms > INSENSITIVE * top if top > 0 else np.zeros(p, bool)
    dof = m - p
    s2 = float(r @ r / dof) if dof > 0 else float("nan")
    tq = float(student.ppf(0.5 + confidence / 2, dof)) if dof > 0 else float("nan")
    cov = np.full((p, p), np.nan)
    idx = np.flatnonzero(sens)
    cond = float("nan")
    if idx.size and dof > 0:
        # on columns scaled to unit norm, so the pseudo-inverse's cut-off judges correlation, not
        # scale: unscaled, a column 1e-6 of the largest fell under it with its variance, and a
        # parameter the features hardly see came out identified to 4e-6 of its bounds
        Js = J[:, idx] / norms[idx]
        A = Js.T @ Js
        cond = float(np.linalg.cond(J[:, idx].T @ J[:, idx]))
        cov[np.ix_(idx, idx)] = s2 * np.linalg.pinv(A, rcond=1e-12) / np.outer(norms[idx], norms[idx])
    out = {"residual_variance": s2, "dof": dof, "t_quantile": tq, "confidence": confidence,
           "condition_number": cond, "parameters": {}}
    sd = np.sqrt(np.clip(np.diag(cov), 0, None))
    for j, n in enumerate(names):
        d = {"jacobian_norm": float(norms[j]), "relative_sensitivity": float(norms[j] / top) if top else 0.0}
        if not sens[j]:
            d.update(identified=False, se_coded=float("inf"), half_width_coded=float("inf"),
                     se=float("inf"), half_width=float("inf"),
                     reason="the features do not depend on it (its Jacobian column is zero)")
        else:
            hw = tq * sd[j]
            frac = hw  # the interval's width over the bounds' span: 2 hw / 2
            ok = bool(np.isfinite(hw) and frac <= max_interval)
            why = "" if ok else (f"its {confidence:.0%} interval spans {frac:.3g} times its bounds "
                                 f"(limit {max_interval:g})")
            if not ok and d["relative_sensitivity"] < WEAK:
                why = (f"the features hardly depend on it (Jacobian column {d['relative_sensitivity']:.2g} of the "
                       f"largest): {why}")
            d.update(identified=ok, se_coded=float(sd[j]), half_width_coded=float(hw),
                     se=float(sd[j] * hr[j]), half_width=float(hw * hr[j]), interval_fraction=float(frac),
                     reason=why)
        out["parameters"][n] = d
    corr = {}
    for a in idx:
        for b in idx:
            if a < b and sd[a] > 0 and sd[b] > 0:
                corr[f"{names[a]}~{names[b]}"] = float(cov[a, b] / (sd[a] * sd[b]))
    out["correlation"] = corr
    for key, c in corr.items():        # a near-perfect correlation explains a wide interval
        if abs(c) > 0.95:
            for n in key.split("~"):
                d = out["parameters"][n]
                if not d["identified"]:
                    d["reason"] += f"; correlated with the other of {key} (r = {c:+.3f})"
    return out


def morris_problem(names: list[str]) -> dict:
    return {"num_vars": len(names), "names": list(names), "bounds": [[-1.0, 1.0]] * len(names)}


def morris_sample(names: list[str], trajectories: int, levels: int, seed: int) -> np.ndarray:
    """Morris trajectories in coded units, ``trajectories * (k + 1)`` rows."""
    from SALib.sample import morris
    return morris.sample(morris_problem(names), N=trajectories, num_levels=levels, seed=seed)


def morris_indices(names: list[str], X: np.ndarray, Y: dict[str, np.ndarray], levels: int) -> dict:
    """Morris ``mu*`` and ``sigma`` of each output in ``Y`` (name -> values per row of ``X``).

    SALib scales an elementary effect by the step in [0, 1] units of the bounds, so ``mu*`` is the
    mean absolute change of the output over a parameter's whole range: in tolerance units here."""
    from SALib.analyze import morris
    prob = morris_problem(names)
    out = {}
    for key, y in Y.items():
        y = np.asarray(y, float)
        if not np.all(np.isfinite(y)):
            continue
        a = morris.analyze(prob, X, y, num_levels=levels, print_to_console=False, seed=0)
        out[key] = {n: {"mu_star": float(a["mu_star"][j]), "sigma": float(a["sigma"][j]), "mu": float(a["mu"][j])}
                    for j, n in enumerate(names)}
    return out


def summarise_morris(indices: dict, names: list[str], seen: float = 0.1) -> dict:
    """Per parameter: the largest ``mu*`` over the features and the feature it is on; ``seen`` when
    that is at least ``seen`` tolerance units (a parameter below it the features do not see)."""
    out = {}
    for n in names:
        best, where = 0.0, None
        for key, d in indices.items():
            if key == "objective":
                continue
            if d[n]["mu_star"] > best:
                best, where = d[n]["mu_star"], key
        out[n] = {"max_mu_star": best, "feature": where, "seen": bool(best >= seen),
                  "objective_mu_star": indices.get("objective", {}).get(n, {}).get("mu_star")}
    return out
