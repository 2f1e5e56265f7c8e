"""Self-contained HTML report of a study (PNG figures embedded as base64), written atomically."""

from __future__ import annotations

import base64
import html
import itertools
from pathlib import Path

import numpy as np

from judder.doe.plots import atomic_write, contour_figure, png_bytes
from judder.doe.screening import half_normal_figure, pareto_figure

CSS = """body{font-family:system-ui,sans-serif;margin:2em;max-width:72em;color:#222}
table{border-collapse:collapse;margin:0.6em 0;font-size:0.9em}td,th{border:1px solid #bbb;padding:2px 8px;
text-align:right}th{background:#eee}td.l,th.l{text-align:left}.note{color:#555;font-style:italic}
img{max-width:48%;margin:0.3em;vertical-align:top}.failed{background:#fdd}"""


def _img(fig) -> str:
    return f'<img src="data:image/png;base64,{base64.b64encode(png_bytes(fig)).decode()}">'


def _num(v, fmt=".5g") -> str:
    return "" if v is None else format(v, fmt) if isinstance(v, (int, float)) else html.escape(str(v))


def _table(header, rows, left=1) -> str:
    h = "".join(f'<th class="{"l" if i < left else ""}">{html.escape(c)}</th>' for i, c in enumerate(header))
    body = []
    for r in rows:
        cls = r.pop("_class", "") if isinstance(r, dict) else ""
        cells = list(r.values()) if isinstance(r, dict) else r
        body.append(
            f'<tr class="{cls}">'
            + "".join(f'<td class="{"l" if i < left else ""}">{c}</td>' for i, c in enumerate(cells))
            + "</tr>"
        )
    return f"<table><tr>{h}</tr>{''.join(body)}</table>"


def _runs_what(spec) -> str:
    """What a run of the study is: a maneuver (with its settings and model) or a Python evaluator."""
    if spec.maneuver is not None:
        extra = ", ".join(f"{k} {v}" for k, v in spec.maneuver_settings.items())
        return (f"Maneuver <code>{html.escape(spec.maneuver)}</code>" + (f" ({html.escape(extra)})" if extra else "")
                + f" on <code>{html.escape(spec.model or 'the default car')}</code>")
    return f"Evaluator <code>{html.escape(spec.evaluator)}</code>"


def build_html(study, result: dict) -> str:
    names = [f.name for f in study.factors]
    resp = [r.name for r in study.spec.responses]
    out = [
        f"<!doctype html><html><head><meta charset='utf-8'><title>{html.escape(study.spec.name)}</title>"
        f"<style>{CSS}</style></head><body><h1>Study {html.escape(study.spec.name)}</h1>",
        f"<p>{html.escape(study.spec.description)}</p>",
        f"<p>{_runs_what(study.spec)}; {result['n_ok']} of "
        f"{result['n_runs']} runs ok.</p><p class='note'>{html.escape(result['design_note'])}</p>",
    ]
    out.append(
        "<h2>Factors</h2>"
        + _table(
            ["factor", "label", "low", "centre", "high", "unit", "transform", "sets"],
            [
                [
                    f["name"],
                    html.escape(f["label"]),
                    _num(f["low"]),
                    _num(f["centre"]),
                    _num(f["high"]),
                    html.escape(f["unit"] or ""),
                    f["transform"],
                    html.escape(", ".join(f["paths"])),
                ]
                for f in result["factors"]
            ],
            left=2,
        )
    )
    rows = []
    for r in result["runs"]:
        row = {"run": r["run_id"], "type": r["point_type"]}
        row.update({f"{n} (coded)": _num(c, ".4g") for n, c in zip(names, r["coded"], strict=True)})
        row.update({n: _num(v, ".5g") for n, v in zip(names, r["natural"], strict=True)})
        row.update({q: _num((r["responses"] or {}).get(q)) for q in resp})
        row["status"] = r["status"]
        row["_class"] = "failed" if r["status"] != "ok" else ""
        rows.append(row)
    header = ["run", "type"] + [f"{n} coded" for n in names] + names + resp + ["status"]
    out.append("<h2>Design and results</h2>" + _table(header, rows, left=2))
    for f in result["failed"]:
        out.append(f"<p class='note'>run {f['run_id']} failed: {html.escape(f['error'])}</p>")
    for rname, eff in result.get("_effects", {}).items():
        out.append(f"<h2>Screening: {html.escape(rname)}</h2><p>Ranking: {' &gt; '.join(eff.ranking())}</p>")
        out.append(_img(pareto_figure(eff, rname)) + _img(half_normal_figure(eff, rname)))
    for rname, rs in result.get("_surfaces", {}).items():
        s = result["fit"][rname]
        out.append(f"<h2>Response surface: {html.escape(rname)}</h2>")
        out.append(
            _table(
                ["Source", "SS", "df", "MS", "F", "p"],
                [
                    [
                        a["source"],
                        _num(a["ss"]),
                        a["df"],
                        _num(a["ms"]),
                        _num(a["f"], ".4g"),
                        _num(a["p"], ".4f"),
                    ]
                    for a in s["anova"]
                ],
            )
        )
        st = s["statistics"]
        out.append(
            f"<p>R<sup>2</sup> = {_num(st['r2'], '.4f')}, adjusted {_num(st['r2_adj'], '.4f')}, "
            f"predicted {_num(st['r2_pred'], '.4f')}, PRESS = {_num(st['press'])}</p>"
        )
        out += [f"<p class='note'>{html.escape(n)}</p>" for n in s["notes"]]
        out.append(
            _table(
                ["Term (coded)", "Coef", "SE", "t", "p"],
                [
                    [
                        c["term"],
                        _num(c["coef"]),
                        _num(c["se"], ".4g"),
                        _num(c["t"], ".4g"),
                        _num(c["p"], ".4f"),
                    ]
                    for c in s["coefficients"]
                ],
            )
        )
        opt = result["optimum"].get(rname)
        fixed = np.array(list(opt["coded"].values())) if opt else None
        for i, j in itertools.combinations(range(len(names)), 2):
            fig = contour_figure(
                rs,
                i,
                j,
                fixed=fixed,
                factors=study.factors,
                response=rname,
                points=None if fixed is None else fixed[None, :],
            )
            out.append(_img(fig))
        if opt:
            out.append(f"<h3>Optimum ({opt['goal']}, {opt['region']})</h3>")
            out.append(
                _table(
                    ["factor", "coded", "natural"],
                    [[n, _num(opt["coded"][n], ".4f"), _num(opt["natural"][n], ".5g")] for n in names],
                )
            )
            out.append(f"<p>Predicted {html.escape(rname)} = {_num(opt['value'])}</p>")
        v = result["verify"].get(rname)
        if v:
            if v["status"] == "ok":
                out.append(
                    f"<p>Verification run: actual {_num(v['actual'])} vs predicted {_num(v['predicted'])} "
                    f"(error {_num(v['error'], '.4g')}, {_num(v['error_percent'], '.3g')} %)</p>"
                )
            else:
                out.append(f"<p class='failed'>Verification run failed: {html.escape(str(v['error']))}</p>")
    out += [f"<p class='note'>{html.escape(n)}</p>" for n in result["notes"]]
    out.append("</body></html>")
    return "\n".join(out)


def write_report(study, result: dict, path) -> Path:
    return atomic_write(path, build_html(study, result).encode("utf-8"))
