"""The steps after a study's design runs: screen, fit, optimise, verify.

Works only from what the study file holds, so a resumed study analyses exactly what a study run in
one go would have. Objects needed by the report (fitted surfaces, effects) are kept under keys
starting with '_' and dropped from the JSON result.
"""

from __future__ import annotations

import numpy as np

from judder.doe.optimize import optimize_surface
from judder.doe.rsm import ResponseSurface
from judder.doe.runner import run_tasks
from judder.doe.screening import main_effects
from judder.errors import ModelError, StudyError


def analyse(study, store, design, evaluator, *, workers: int, scheduler: str | None, pool=None) -> dict:
    spec = study.spec
    steps = {"optimize" if s == "optimise" else s for s in spec.steps}
    runs = store.runs("design")
    ok = [r for r in runs if r["status"] == "ok"]
    failed = [
        {"run_id": r["run_id"], "point_type": r["point_type"], "error": (r["error"] or "").splitlines()[0]}
        for r in runs
        if r["status"] == "failed"
    ]
    names = [f.name for f in study.factors]
    result: dict = {
        "study": spec.name,
        "evaluator": spec.evaluator,
        "maneuver": spec.maneuver,
        "maneuver_settings": dict(spec.maneuver_settings),
        "design": design.to_dict() | {"coded": None},
        "design_note": design.note,
        "n_runs": design.n_runs,
        "n_ok": len(ok),
        "failed": failed,
        "runs": [
            {
                k: r[k]
                for k in ("run_id", "point_type", "coded", "natural", "responses", "status", "wall_time")
            }
            for r in runs
        ],
        "factors": [f.describe() for f in study.factors],
        "notes": [],
    }
    if len(runs) < design.n_runs:
        raise StudyError(f"only {len(runs)} of {design.n_runs} runs are in the study file")
    if not ok:  # nothing to analyse is a failed study, not a finished one
        raise StudyError(f"all {len(runs)} design runs failed, the first with: {failed[0]['error']} "
                         f"(the runs and their errors are in {store.path})")
    returned = sorted(set().union(*(r["responses"] or {} for r in ok)))
    missing = [r.name for r in spec.responses if r.name not in returned]
    if missing:
        raise StudyError(f"no run returned response(s) {missing}; the evaluator returns {returned}")
    if failed:
        result["notes"].append(f"{len(failed)} run(s) failed and are left out of the analysis")
    X = np.array([r["coded"] for r in ok]) if ok else np.zeros((0, len(names)))
    result["screening"], result["fit"], result["optimum"], result["verify"] = {}, {}, {}, {}
    result["_effects"], result["_surfaces"] = {}, {}
    for resp in spec.responses:
        rname = resp.name
        rows = [
            (x, r["responses"].get(rname))
            for x, r in zip(X, ok, strict=True)
            if r["responses"].get(rname) is not None
        ]
        if not rows:
            result["notes"].append(f"no run returned response {rname!r}")
            continue
        Xr = np.array([x for x, _ in rows])
        yr = np.array([v for _, v in rows], dtype=float)
        if "screen" in steps:
            try:
                eff = main_effects(Xr, yr, names)
                result["screening"][rname] = eff.to_dict()
                result["_effects"][rname] = eff
            except ModelError as exc:
                result["notes"].append(f"screening {rname}: {exc.reason}")
        if "fit" in steps or "optimize" in steps or "verify" in steps:
            try:
                rs = ResponseSurface(spec.fit.model, factor_names=names, factors=study.factors).fit(Xr, yr)
            except ModelError as exc:
                result["notes"].append(f"fit {rname}: {exc.reason}")
                continue
            result["fit"][rname] = rs.summary()
            result["_surfaces"][rname] = rs
            goal = {"minimise": "minimize", "maximise": "maximize"}.get(resp.goal, resp.goal)
            if goal != "none" and ("optimize" in steps or "verify" in steps):
                radius = design.alpha if spec.optimize.region == "sphere" else None
                opt = optimize_surface(
                    rs,
                    goal=goal,
                    region=spec.optimize.region,
                    radius=radius,
                    n_starts=spec.optimize.starts,
                    seed=spec.optimize.seed,
                    factors=study.factors,
                )
                result["optimum"][rname] = opt.to_dict()
    if "verify" in steps and result["optimum"]:
        _verify(study, store, result, evaluator, workers=workers, scheduler=scheduler, pool=pool)
    return result


def _verify(study, store, result, evaluator, *, workers, scheduler, pool=None) -> None:
    """One run of the evaluator at each optimum (stage 'verify'), stored like any other run."""
    targets = list(result["optimum"].items())
    have = {r["run_id"]: r for r in store.runs("verify")}
    tasks = []
    for i, (_, opt) in enumerate(targets, start=1):
        if i not in have:
            tasks.append((i, opt["parameters"]))
    lookup = {i: opt for i, (_, opt) in enumerate(targets, start=1)}

    def on_done(i, res):
        opt = lookup[i]
        store.add_run(
            stage="verify",
            run_id=i,
            point_type="verify",
            coded=list(opt["coded"].values()),
            natural=list(opt["natural"].values()),
            params=opt["parameters"],
            responses=res["responses"],
            status=res["status"],
            wall_time=res["wall_time"],
            error=res["error"],
            worker=res["worker"],
            info=res.get("info"),
        )

    run_tasks(
        evaluator,
        tasks,
        on_done,
        workers=min(workers, len(tasks)) if workers else 0,
        scheduler=scheduler,
        progress=False,
        pool=pool,
    )
    have = {r["run_id"]: r for r in store.runs("verify")}
    for i, (rname, opt) in enumerate(targets, start=1):
        r = have[i]
        if r["status"] != "ok" or rname not in (r["responses"] or {}):
            result["verify"][rname] = {"status": "failed", "error": r["error"], "predicted": opt["value"]}
            continue
        actual, pred = r["responses"][rname], opt["value"]
        result["verify"][rname] = {
            "status": "ok",
            "predicted": pred,
            "actual": actual,
            "error": actual - pred,
            "error_percent": 100.0 * (actual - pred) / actual if actual else None,
            "all_responses": r["responses"],
        }
