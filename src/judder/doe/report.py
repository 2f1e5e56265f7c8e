"""HTML report of a study: the page, tables and embedded figures are ``judder.report.html``'s, the
same as the run report's; this module only chooses what goes in it."""

from __future__ import annotations

import html
import itertools
from pathlib import Path

import numpy as np

from judder.doe.plots import contour_figure, png_bytes
from judder.doe.screening import half_normal_figure, pareto_figure
from judder.report.html import png_figure, table
from judder.report.html import write_report as _write_page


def _num(v, fmt=".5g") -> str:
    """A number in ``fmt``; other values as text (``table`` escapes it); None as an empty cell."""
    return "" if v is None else format(v, fmt) if isinstance(v, (int, float)) else str(v)


def _fig(fig, caption: str) -> str:
    return png_figure(png_bytes(fig), caption, half=True)


def _rows(header: list[str], rows: list[list]) -> list[dict]:
    return [dict(zip(header, r, strict=True)) for r in rows]


def _runs_what(spec) -> str:
    """What a run of the study is: a maneuver (with its settings and model) or a Python evaluator."""
    if spec.maneuver is not None:
        extra = ", ".join(f"{k} {v}" for k, v in spec.maneuver_settings.items())
        return (f"Maneuver <code>{html.escape(spec.maneuver)}</code>" + (f" ({html.escape(extra)})" if extra else "")
                + f" on <code>{html.escape(spec.model or 'the default car')}</code>")
    return f"Evaluator <code>{html.escape(spec.evaluator)}</code>"


def _surface(study, result: dict, rname: str, rs) -> str:
    names = [f.name for f in study.factors]
    s = result["fit"][rname]
    out = [table(_rows(["Source", "SS", "df", "MS", "F", "p"],
                       [[a["source"], _num(a["ss"]), a["df"], _num(a["ms"]), _num(a["f"], ".4g"), _num(a["p"], ".4f")]
                        for a in s["anova"]]))]
    st = s["statistics"]
    out.append(f"<p>R<sup>2</sup> = {_num(st['r2'], '.4f')}, adjusted {_num(st['r2_adj'], '.4f')}, "
               f"predicted {_num(st['r2_pred'], '.4f')}, PRESS = {html.escape(_num(st['press']))}</p>")
    out += [f"<p class='note'>{html.escape(n)}</p>" for n in s["notes"]]
    out.append(table(_rows(["Term (coded)", "Coef", "SE", "t", "p"],
                           [[c["term"], _num(c["coef"]), _num(c["se"], ".4g"), _num(c["t"], ".4g"), _num(c["p"], ".4f")]
                            for c in s["coefficients"]])))
    opt = result["optimum"].get(rname)
    fixed = np.array(list(opt["coded"].values())) if opt else None
    for i, j in itertools.combinations(range(len(names)), 2):
        fig = contour_figure(rs, i, j, fixed=fixed, factors=study.factors, response=rname,
                             points=None if fixed is None else fixed[None, :])
        out.append(_fig(fig, f"{rname} over {names[i]} and {names[j]} (other factors at the optimum)"
                        if opt else f"{rname} over {names[i]} and {names[j]}"))
    if opt:
        out.append(f"<h3>Optimum ({html.escape(str(opt['goal']))}, {html.escape(str(opt['region']))})</h3>")
        out.append(table(_rows(["factor", "coded", "natural"],
                               [[n, _num(opt["coded"][n], ".4f"), _num(opt["natural"][n], ".5g")] for n in names])))
        out.append(f"<p>Predicted {html.escape(rname)} = {html.escape(_num(opt['value']))}</p>")
    v = result["verify"].get(rname)
    if v:
        if v["status"] == "ok":
            out.append(f"<p>Verification run: actual {_num(v['actual'])} vs predicted {_num(v['predicted'])} "
                       f"(error {_num(v['error'], '.4g')}, {_num(v['error_percent'], '.3g')} %)</p>")
        else:
            out.append(f"<p class='failed'>Verification run failed: {html.escape(str(v['error']))}</p>")
    return "\n".join(out)


def sections(study, result: dict) -> tuple[str, list[tuple[str, str]]]:
    """(intro HTML, [(heading, HTML body)]) of the study's report."""
    names = [f.name for f in study.factors]
    resp = [r.name for r in study.spec.responses]
    intro = (f"<p>{html.escape(study.spec.description)}</p>"
             f"<p>{_runs_what(study.spec)}; {result['n_ok']} of {result['n_runs']} runs ok.</p>"
             f"<p class='note'>{html.escape(result['design_note'])}</p>")
    out = [("Factors", table(_rows(
        ["factor", "label", "low", "centre", "high", "unit", "transform", "sets"],
        [[f["name"], f["label"], _num(f["low"]), _num(f["centre"]), _num(f["high"]), f["unit"] or "",
          f["transform"], ", ".join(f["paths"])] for f in result["factors"]])))]
    header = ["run", "type"] + [f"{n} coded" for n in names] + names + resp + ["status"]
    rows, classes = [], []
    for r in result["runs"]:
        rows.append([r["run_id"], r["point_type"]] + [_num(c, ".4g") for c in r["coded"]]
                    + [_num(v, ".5g") for v in r["natural"]]
                    + [_num((r["responses"] or {}).get(q)) for q in resp] + [r["status"]])
        classes.append("failed" if r["status"] != "ok" else "")
    body = table(_rows(header, rows), columns=header, classes=classes)
    body += "".join(f"<p class='note'>run {f['run_id']} failed: {html.escape(f['error'])}</p>"
                    for f in result["failed"])
    out.append(("Design and results", body))
    for rname, eff in result.get("_effects", {}).items():
        out.append((f"Screening: {rname}", f"<p>Ranking: {' &gt; '.join(html.escape(t) for t in eff.ranking())}</p>"
                    + _fig(pareto_figure(eff, rname), f"{rname}: Pareto chart of the effects")
                    + _fig(half_normal_figure(eff, rname), f"{rname}: half-normal plot of the effects")))
    for rname, rs in result.get("_surfaces", {}).items():
        out.append((f"Response surface: {rname}", _surface(study, result, rname, rs)))
    if result["notes"]:
        out.append(("Notes", "".join(f"<p class='note'>{html.escape(n)}</p>" for n in result["notes"])))
    return intro, out


def write_report(study, result: dict, path) -> Path:
    intro, secs = sections(study, result)
    return _write_page(path, f"Study {study.spec.name}", secs, intro=intro)
