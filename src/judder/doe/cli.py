"""Commands ``judder rsm fit``, ``judder study`` and ``judder doe design`` (registered by judder.cli).

Each command is a thin wrapper over a Python function in this module or in judder.doe.study.
"""

from __future__ import annotations

from pathlib import Path

import typer

from judder.errors import ModelError


def _parse_levels(text: str | None, names: list[str]):
    """'A=60:70,B=70:90' -> Factor objects (linear) used only to code natural columns."""
    from judder.doe.factors import Factor

    if not text:
        raise ModelError("--natural needs --levels NAME=LOW:HIGH,... to code the factors", field="--levels")
    levels = {}
    for item in text.split(","):
        name, sep, rng = item.partition("=")
        lo, sep2, hi = rng.partition(":")
        try:
            levels[name.strip()] = (float(lo), float(hi))
        except ValueError:
            raise ModelError(
                f"cannot read level {item!r}; expected NAME=LOW:HIGH", field="--levels"
            ) from None
        if not sep or not sep2:
            raise ModelError(f"cannot read level {item!r}; expected NAME=LOW:HIGH", field="--levels")
    missing = [n for n in names if n not in levels]
    if missing:
        raise ModelError(f"no levels for {missing}", field="--levels")
    return [Factor(name=n, paths=[n], low=levels[n][0], high=levels[n][1]) for n in names]


def rsm_fit_csv(
    path,
    response: str,
    factors: list[str],
    model: str = "quadratic",
    coded: bool = True,
    levels: str | None = None,
):
    """Fit a response surface to columns of a CSV file; returns the fitted ResponseSurface."""
    import pandas as pd

    from judder.doe.rsm import ResponseSurface

    path = Path(path)
    try:
        df = pd.read_csv(path)
    except FileNotFoundError:
        raise ModelError("data file not found", file=str(path)) from None
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as exc:
        raise ModelError(f"cannot read CSV: {exc}", file=str(path)) from None
    missing = [c for c in factors + [response] if c not in df.columns]
    if missing:
        raise ModelError(f"columns {missing} not in {list(df.columns)}", file=str(path))
    fac = None if coded else _parse_levels(levels, factors)
    terms = [t.strip() for t in model.split(",")] if "," in model or "*" in model or "^" in model else model
    rs = ResponseSurface(terms, factor_names=factors, factors=fac)
    try:
        return rs.fit(df[factors].to_numpy(float), df[response].to_numpy(float), coded=coded)
    except ModelError as exc:
        raise ModelError(exc.reason, file=str(path), field=exc.field) from None


def design_table(
    kind: str,
    k: int = 0,
    names: str | None = None,
    alpha: str = "orthogonal",
    face: str = "circumscribed",
    center: int = 1,
    runs: int | None = None,
    seed: int = 0,
    generators: str | None = None,
    resolution: int | None = None,
):
    from judder.doe.designs import make_design
    from judder.doe.study import check_design_size

    factors = [n.strip() for n in names.split(",")] if names else k
    if not factors:
        raise ModelError("give the number of factors (--k) or their names (--names)")
    n_factors = len(factors) if isinstance(factors, list) else k
    if n_factors < 1:
        raise ModelError(f"--k must be at least 1, got {k}", field="--k")
    if center < 0 or (runs is not None and runs < 1):
        raise ModelError("--center must be 0 or more and --runs 1 or more", field="--center/--runs")
    check_design_size(kind, n_factors, center=center, runs=runs, generators=generators)
    opts: dict = {}
    if kind in ("ccd", "central_composite"):
        a = alpha if alpha in ("orthogonal", "rotatable") else _float(alpha, "--alpha")
        opts = {"alpha": a, "face": face, "center": center, "generators": generators}
    elif kind == "box_behnken":
        opts = {"center": center}
    elif kind in ("lhs", "latin_hypercube"):
        if not runs:
            raise ModelError("a Latin hypercube needs --runs", field="--runs")
        opts = {"n_runs": runs, "seed": seed}
    elif kind == "fractional_factorial":
        opts = {"generators": generators, "resolution": resolution}
    d = make_design(kind, factors, **opts)
    check_design_size(kind, n_factors, runs=d.n_runs)
    return d


def _float(text: str, field: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise ModelError(
            f"expected a number, 'orthogonal' or 'rotatable', got {text!r}", field=field
        ) from None


def register(app: typer.Typer) -> None:
    from judder.console import emit

    rsm_app = typer.Typer(no_args_is_help=True, help="Response surfaces fitted to tabulated data.")
    doe_app = typer.Typer(no_args_is_help=True, help="Experimental designs.")

    @rsm_app.command("fit")
    def rsm_fit(
        data: Path = typer.Argument(..., help="CSV file with factor and response columns."),
        response: str = typer.Option(..., "--response", help="Response column."),
        factors: str = typer.Option(..., "--factors", help="Factor columns, comma separated."),
        model: str = typer.Option(
            "quadratic", "--model", help="linear, interaction, quadratic or terms 'A,B,A*B,A^2'."
        ),
        coded: bool = typer.Option(True, "--coded/--natural", help="Are the factor columns coded?"),
        levels: str = typer.Option(None, "--levels", help="With --natural: A=LOW:HIGH,B=LOW:HIGH."),
        as_json: bool = typer.Option(False, "--json", help="Print JSON."),
    ) -> None:
        """Fit a response surface (coded units) and print coefficients and the ANOVA table."""
        rs = rsm_fit_csv(data, response, [f.strip() for f in factors.split(",")], model, coded, levels)
        emit(rs.summary(), as_json, rs.text())

    @doe_app.command("design")
    def doe_design(
        kind: str = typer.Argument(
            "ccd", help="ccd, full_factorial, fractional_factorial, plackett_burman, box_behnken, lhs"
        ),
        k: int = typer.Option(0, "--k", help="Number of factors."),
        names: str = typer.Option(None, "--names", help="Factor names, comma separated."),
        alpha: str = typer.Option("orthogonal", "--alpha", help="CCD alpha: number, orthogonal, rotatable."),
        face: str = typer.Option("circumscribed", "--face", help="circumscribed, faced, inscribed."),
        center: int = typer.Option(1, "--center", help="Centre points."),
        runs: int = typer.Option(None, "--runs", help="Runs (Latin hypercube)."),
        seed: int = typer.Option(0, "--seed", help="Seed (Latin hypercube)."),
        generators: str = typer.Option(None, "--generators", help="Fractional generators 'a b c abc'."),
        resolution: int = typer.Option(None, "--resolution", help="Fractional resolution."),
        csv: Path = typer.Option(None, "--csv", help="Also write the coded design to this CSV."),
        as_json: bool = typer.Option(False, "--json", help="Print JSON."),
    ) -> None:
        """Print a design in coded units with the point type of each run."""
        if csv:
            from judder.io import check_writable

            check_writable(csv, "--csv")
        d = design_table(kind, k, names, alpha, face, center, runs, seed, generators, resolution)
        if csv:
            from judder.doe.plots import atomic_write

            atomic_write(csv, d.to_frame().to_csv().encode())
        emit(d.to_dict(), as_json, d.note + "\n\n" + d.to_frame().to_string())

    def study(
        file: Path = typer.Argument(..., help="Study YAML file."),
        resume: bool = typer.Option(False, "--resume", help="Continue a stopped study."),
        scheduler: str = typer.Option(None, "--scheduler", help="Dask scheduler, tcp://HOST:PORT."),
        workers: int = typer.Option(None, "--workers", help="Local worker processes (default 2)."),
        store: Path = typer.Option(None, "--store", help="Study file (SQLite); default next to the YAML."),
        report: Path = typer.Option(None, "--report", help="HTML report path."),
        as_json: bool = typer.Option(False, "--json", help="Print JSON."),
    ) -> None:
        """Run a design-of-experiments study: design runs, then screen / fit / optimise / verify."""
        from judder.doe.study import run_study

        res = run_study(
            file,
            resume=resume,
            workers=workers,
            scheduler=scheduler,
            store=str(store) if store else None,
            report=str(report) if report else None,
        )
        emit(res, as_json, _study_text(res))

    app.add_typer(rsm_app, name="rsm")
    app.add_typer(doe_app, name="doe")
    app.command("study")(study)


def _study_text(res: dict) -> str:
    lines = [
        f"study {res['study']}: {res['n_ok']}/{res['n_runs']} runs ok "
        f"({res['executed_runs']} run now, {res['resumed_runs']} from the study file)"
    ]
    for f in res["failed"]:
        lines.append(f"  run {f['run_id']} failed: {f['error']}")
    for r, s in res["screening"].items():
        lines.append(f"screening {r}: " + " > ".join(s["ranking"]))
    for r, s in res["fit"].items():
        st = s["statistics"]
        lines.append(
            f"fit {r}: R^2 {st['r2']:.4f}, adj {st['r2_adj']:.4f}, pred "
            f"{st['r2_pred'] if st['r2_pred'] is None else format(st['r2_pred'], '.4f')}"
        )
    for r, o in res["optimum"].items():
        nat = ", ".join(f"{k} = {v:.4g}" for k, v in o["natural"].items())
        lines.append(f"optimum {r} ({o['goal']}): {o['value']:.6g} at {nat}")
    for r, v in res["verify"].items():
        if v["status"] == "ok":
            lines.append(
                f"verify {r}: actual {v['actual']:.6g} vs predicted {v['predicted']:.6g} "
                f"({v['error_percent']:.3g} %)"
            )
        else:
            lines.append(f"verify {r}: failed")
    lines += [f"note: {n}" for n in res["notes"]]
    if res.get("report"):
        lines.append(f"report: {res['report']}")
    return "\n".join(lines)
