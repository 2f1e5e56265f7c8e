"""A study: a YAML file naming an evaluator, its responses, the factors, a design and the steps.

    judder study STUDY.yaml [--resume] [--scheduler tcp://host:port] [--workers N]

Steps after the design runs: ``screen`` (main effects, Pareto), ``fit`` (response surface and
ANOVA), ``optimize`` (SLSQP on the fitted surface), ``verify`` (evaluate at the optimum and compare
with the prediction). Every run lives in the study file (SQLite), so ``resume`` continues a
stopped study. Bad study files raise ModelError; problems running a study raise StudyError.
"""

from __future__ import annotations

import hashlib
import json
import math
import time
from pathlib import Path
from typing import Any, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from judder.doe.designs import Design, make_design
from judder.doe.factors import Factor, parameters, to_natural
from judder.doe.runner import load_evaluator, run_tasks, worker_pool
from judder.doe.store import StudyStore
from judder.errors import Interrupted, ModelError, StudyError

Num = float | str


class _Spec(BaseModel):
    model_config = ConfigDict(extra="forbid")


class ResponseSpec(_Spec):
    name: str
    goal: Literal["minimize", "maximize", "minimise", "maximise", "none"] = "minimize"
    unit: str | None = None
    label: str = ""


class FactorSpec(_Spec):
    name: str
    label: str = ""
    paths: list[str] | str
    low: Num
    high: Num
    centre: Num | None = None
    transform: Literal["linear", "scale", "shore", "angle"] = "linear"
    unit: str | None = None
    dimension: str = "dimensionless"
    base: Num | dict[str, Num] | None = None
    base_dimension: str | None = None
    shore_ref: float | None = None


class DesignSpec(_Spec):
    type: str = "ccd"
    alpha: float | Literal["orthogonal", "rotatable"] = "orthogonal"
    face: Literal["circumscribed", "faced", "inscribed"] = "circumscribed"
    center: int = Field(1, ge=0)
    generators: str | None = None
    resolution: int | None = None
    runs: int | None = None
    seed: int = 0


class FitSpec(_Spec):
    model: Literal["linear", "interaction", "quadratic"] | list[str] = "quadratic"


class OptimizeSpec(_Spec):
    region: Literal["cube", "sphere"] = "cube"
    starts: int = Field(10, ge=1)
    seed: int = 0


class ExecutionSpec(_Spec):
    workers: int = Field(2, ge=0)
    scheduler: str | None = None


class StudySpec(_Spec):
    name: str
    description: str = ""
    # what a run is: a maneuver (a shipped name or a file, with settings, on a model file: the
    # shipped car by default), or a Python evaluator 'package.module:function' (a study file is code)
    maneuver: str | None = None
    maneuver_settings: dict[str, Any] = Field(default_factory=dict)
    model: str | None = None
    evaluator: str | None = None
    evaluator_options: dict[str, Any] = Field(default_factory=dict)
    responses: list[ResponseSpec] = Field(min_length=1)
    factors: list[FactorSpec] = Field(min_length=1)
    design: DesignSpec = Field(default_factory=DesignSpec)
    steps: list[Literal["screen", "fit", "optimize", "optimise", "verify"]] = ["fit", "optimize", "verify"]
    fit: FitSpec = Field(default_factory=FitSpec)
    optimize: OptimizeSpec = Field(default_factory=OptimizeSpec)
    execution: ExecutionSpec = Field(default_factory=ExecutionSpec)
    store: str | None = None
    report: str | None = None

    @model_validator(mode="after")
    def _one_source(self):
        if (self.maneuver is None) == (self.evaluator is None):
            raise ValueError("give either a maneuver (a shipped name or a file) or an evaluator "
                             "('package.module:function')")
        if self.evaluator is not None and (self.maneuver_settings or self.model):
            raise ValueError("maneuver_settings and model belong to a maneuver study, not to an evaluator")
        return self


# A design is built (and a study's runs stored) before any run starts: bound what a few characters of
# a study file or option can ask for (2^k grows past memory long before k = 64).
MAX_FACTORS = 50
MAX_RUNS = 10_000


def check_design_size(kind: str, k: int, *, center: int = 0, runs: int | None = None,
                      generators: str | None = None, file: str | None = None) -> None:
    """Refuse a design with more than MAX_FACTORS factors or MAX_RUNS runs, before it is built."""
    if k > MAX_FACTORS:
        raise ModelError(f"{k} factors; a design takes 1 to {MAX_FACTORS}", file=file, field="factors")
    cube = 2 ** sum(1 for w in generators.split() if len(w.lstrip("+-")) == 1) if generators else 2 ** k
    n = {"full_factorial": 2 ** k, "ccd": cube + 2 * k + center, "central_composite": cube + 2 * k + center,
         "fractional_factorial": cube if generators else 0, "box_behnken": 2 * k * (k - 1) + center,
         "lhs": runs or 0, "latin_hypercube": runs or 0}.get(kind, 0)
    if n > MAX_RUNS or center > MAX_RUNS:
        raise ModelError(f"a {kind} design of {k} factors has {max(n, center)} runs; at most {MAX_RUNS}",
                         file=file, field="design")


def _goal(g: str) -> str:
    return {"minimise": "minimize", "maximise": "maximize"}.get(g, g)


def load_spec(path) -> StudySpec:
    """Read and check a study file; the model files' YAML reader, so duplicate keys, alias bombs,
    directories and binary files are refused with the file and line."""
    from judder.model.yamlio import load_yaml

    path = Path(path)
    data, smap = load_yaml(path)
    if not isinstance(data, dict):
        raise ModelError("a study file must be a mapping", file=str(path))
    try:
        return StudySpec.model_validate(data)
    except ValidationError as exc:
        err = exc.errors()[0]
        loc = err["loc"]
        # name list items by their 'name' (factors.DV1.low) rather than their index
        parts, node = [], data
        for p in loc:
            if (
                isinstance(p, int)
                and isinstance(node, list)
                and p < len(node)
                and isinstance(node[p], dict)
                and "name" in node[p]
            ):
                parts.append(str(node[p]["name"]))
            else:
                parts.append(str(p))
            node = node[p] if isinstance(node, (dict, list)) and _has(node, p) else None
        more = f" (and {len(exc.errors()) - 1} more)" if len(exc.errors()) > 1 else ""
        _, line = smap.locate(tuple(p for p in loc if isinstance(p, (str, int))))
        raise ModelError(err["msg"] + more, file=str(path), line=line, field=".".join(parts)) from None


def _has(node, p) -> bool:
    return (isinstance(node, dict) and p in node) or (
        isinstance(node, list) and isinstance(p, int) and p < len(node)
    )


class Study:
    def __init__(self, spec: StudySpec, file: str | None = None, base_dir=None):
        self.spec, self.file = spec, file
        self.base_dir = Path(base_dir) if base_dir else (Path(file).parent if file else Path.cwd())
        names = [f.name for f in spec.factors]
        if len(set(names)) != len(names):
            raise ModelError("factor names must be unique", file=file, field="factors")
        try:
            self.factors = [Factor(**f.model_dump()) for f in spec.factors]
        except ModelError as exc:
            raise ModelError(exc.reason, file=file, field=exc.field) from None
        self.responses = spec.responses
        stem = Path(file).stem if file else spec.name
        self.store_path = self.base_dir / (spec.store or f"{stem}.sqlite")
        self.report_path = self.base_dir / (spec.report or f"{stem}-report.html")

    @classmethod
    def from_yaml(cls, path) -> "Study":
        return cls(load_spec(path), file=str(path))

    # --- definition ---------------------------------------------------------------------------
    def build_design(self) -> Design:
        d = self.spec.design
        opts: dict[str, Any] = {}
        if d.type in ("ccd", "central_composite"):
            opts = {"alpha": d.alpha, "face": d.face, "center": d.center, "generators": d.generators}
        elif d.type == "box_behnken":
            opts = {"center": d.center}
        elif d.type == "fractional_factorial":
            opts = {"generators": d.generators, "resolution": d.resolution}
        elif d.type in ("latin_hypercube", "lhs"):
            if not d.runs:
                raise ModelError("a Latin hypercube needs 'runs'", file=self.file, field="design.runs")
            opts = {"n_runs": d.runs, "seed": d.seed}
        check_design_size(d.type, len(self.factors), center=d.center, runs=d.runs, generators=d.generators,
                          file=self.file)
        try:
            design = make_design(d.type, self.factors, **opts)
        except ModelError as exc:
            raise ModelError(exc.reason, file=self.file, field="design") from None
        check_design_size(d.type, len(self.factors), runs=design.n_runs, file=self.file)
        return design

    def evaluator(self):
        """The study's evaluator: a maneuver's (``ManeuverEvaluator``, its responses checked against the
        study's) or the named Python function with its options."""
        if self.spec.evaluator is not None:
            return load_evaluator(self.spec.evaluator, self.spec.evaluator_options, file=self.file)
        from judder.maneuvers.base import ManeuverEvaluator
        from judder.maneuvers.files import shipped_maneuvers
        base = Path(self.file).resolve().parent if self.file else Path.cwd()
        name = self.spec.maneuver
        man = name if name in shipped_maneuvers() else str(base / name)
        model = None if self.spec.model is None else str(base / self.spec.model)
        if model is not None and not Path(model).is_file():
            raise ModelError("model file not found", file=self.file, field="model")
        unknown = set(self.spec.evaluator_options) - {"statics"}
        if unknown:
            raise ModelError(f"a maneuver study takes only the evaluator option 'statics', got {sorted(unknown)}",
                             file=self.file, field="evaluator_options")
        ev = ManeuverEvaluator(man, dict(self.spec.maneuver_settings), model,
                               statics=self.spec.evaluator_options.get("statics", "nominal"))
        try:
            m = ev.build()
        except ModelError as exc:
            raise ModelError(exc.reason, file=exc.file or self.file, line=exc.line,
                             field=exc.field if exc.file else f"maneuver_settings.{exc.field}") from None
        for i, r in enumerate(self.spec.responses):
            if r.name not in m.response_specs:
                from judder.model.errors import did_you_mean
                raise ModelError(f"maneuver {m.name!r} has no response {r.name!r}"
                                 + did_you_mean(r.name, m.response_specs), file=self.file, field=f"responses.{i}.name")
        return ev

    def fingerprint(self) -> str:
        """What makes two runs of 'the same study' (execution, steps and outputs may change)."""
        keep = self.spec.model_dump(
            include={"evaluator", "evaluator_options", "maneuver", "maneuver_settings", "model", "responses",
                     "factors", "design"}
        )
        return hashlib.sha256(json.dumps(keep, sort_keys=True, default=str).encode()).hexdigest()

    # --- running ------------------------------------------------------------------------------
    def _open(self, resume: bool) -> tuple[StudyStore, Design]:
        existed = self.store_path.exists()
        store = StudyStore(self.store_path)
        fp = store.get_meta("fingerprint")
        if existed and fp is not None:
            if not resume:
                store.close()
                raise StudyError(
                    f"{self.store_path} already holds this study's runs; use --resume to continue "
                    f"or remove the file to start again"
                )
            if fp != self.fingerprint():
                store.close()
                raise StudyError(
                    f"{self.store_path} was made from a different study definition "
                    f"(evaluator, responses, factors or design changed)"
                )
            return store, Design.from_dict(store.get_meta("design"))
        design = self.build_design()
        store.set_meta("design", design.to_dict())
        store.set_meta("spec", self.spec.model_dump(mode="json"))
        store.set_meta("fingerprint", self.fingerprint())
        return store, design

    def run(
        self,
        resume: bool = False,
        workers: int | None = None,
        scheduler: str | None = None,
        progress: bool | None = None,
        report: bool = True,
        limit: int | None = None,
    ) -> dict:
        """Run the design runs not yet in the study file, then the steps. ``limit``: run at most
        that many of them (in run order); while runs are missing the steps are left for a resume and
        the result only counts the runs (``complete`` false)."""
        t_start = time.perf_counter()
        from judder.io import check_writable

        check_writable(self.store_path, "store")   # outputs checked before any run
        if report:
            check_writable(self.report_path, "report")
        evaluator = self.evaluator()
        workers = self.spec.execution.workers if workers is None else workers
        scheduler = scheduler or self.spec.execution.scheduler
        store, design = self._open(resume)
        timings: dict[str, float] = {}
        try:
            natural = to_natural(design.coded, self.factors)
            done = store.done_ids("design")
            tasks, info = [], {}
            for i in range(design.n_runs):
                rid = i + 1
                if rid in done:
                    continue
                p = parameters(natural[i], self.factors)
                tasks.append((rid, p))
                info[rid] = (design.point_type[i], design.coded[i], natural[i], p)
            if limit is not None:
                tasks = tasks[: max(0, limit)]

            def on_done(rid, res):
                pt, c, nat, p = info[rid]
                store.add_run(
                    stage="design",
                    run_id=rid,
                    point_type=pt,
                    coded=c,
                    natural=nat,
                    params=p,
                    responses=res["responses"],
                    status=res["status"],
                    wall_time=res["wall_time"],
                    error=res["error"],
                    worker=res["worker"],
                    info=res.get("info"),
                )

            # one pool for the design and the verification runs: its workers start and warm up once
            with worker_pool(evaluator, workers, scheduler) as pool:
                t0 = time.perf_counter()
                n_new = run_tasks(
                    evaluator,
                    tasks,
                    on_done,
                    workers=workers,
                    scheduler=scheduler,
                    progress=progress,
                    label=self.spec.name,
                    pool=pool,
                )
                timings["design_s"] = time.perf_counter() - t0
                if len(store.done_ids("design")) < design.n_runs:
                    timings["total_s"] = time.perf_counter() - t_start
                    return {
                        "study": self.spec.name,
                        "complete": False,
                        "n_runs": design.n_runs,
                        "executed_runs": n_new,
                        "resumed_runs": len(done),
                        "store": str(self.store_path),
                        "timings": timings,
                    }
                from judder.doe.analysis import analyse

                t0 = time.perf_counter()
                result = analyse(self, store, design, evaluator, workers=workers, scheduler=scheduler, pool=pool)
                timings["analysis_s"] = time.perf_counter() - t0
            result["complete"] = True
            result["executed_runs"] = n_new
            result["resumed_runs"] = len(done)
            if report:
                from judder.doe.report import write_report

                t0 = time.perf_counter()
                write_report(self, result, self.report_path)
                timings["report_s"] = time.perf_counter() - t0
                result["report"] = str(self.report_path)
            result["store"] = str(self.store_path)
            timings["total_s"] = time.perf_counter() - t_start
            result["timings"] = timings
            store.set_meta("result", _jsonable(result))
            return _jsonable(result)
        except KeyboardInterrupt as exc:  # each finished run is committed; nothing else is written
            n = len(store.done_ids("design"))
            raise Interrupted(
                (f"{exc.where}; " if getattr(exc, "where", "") else "")
                + f"study {self.spec.name}: {n} of {design.n_runs} "
                f"design runs are in {self.store_path}, continue with --resume (no report written)",
                code=getattr(exc, "code", 130),
            ) from None
        finally:
            store.close()


def _jsonable(o):
    if isinstance(o, dict):
        return {str(k): _jsonable(v) for k, v in o.items() if not str(k).startswith("_")}
    if isinstance(o, (list, tuple)):
        return [_jsonable(v) for v in o]
    if isinstance(o, np.ndarray):
        return _jsonable(o.tolist())
    if isinstance(o, (np.floating, float)):
        return None if not math.isfinite(float(o)) else float(o)
    if isinstance(o, np.integer):
        return int(o)
    return o


def run_study(
    path,
    resume: bool = False,
    workers: int | None = None,
    scheduler: str | None = None,
    progress: bool | None = None,
    store: str | None = None,
    report: str | None = None,
    limit: int | None = None,
) -> dict:
    """Python entry behind ``judder study``."""
    study = Study.from_yaml(path)
    if store:
        study.store_path = Path(store)
    if report:
        study.report_path = Path(report)
    return study.run(resume=resume, workers=workers, scheduler=scheduler, progress=progress, limit=limit)
