"""A self-contained HTML report: one page, figures embedded as base64 PNG, tables, no scripts from
elsewhere. Written atomically."""

from __future__ import annotations

import base64
import html
from pathlib import Path

from judder import __version__
from judder.io import write_text

_CSS = """body{font-family:system-ui,sans-serif;max-width:980px;margin:2em auto;color:#222}
h1{font-size:1.6em}h2{font-size:1.2em;margin-top:1.6em;border-bottom:1px solid #ccc}
table{border-collapse:collapse;margin:.5em 0}td,th{border:1px solid #ccc;padding:.2em .6em;text-align:right}
th{background:#f3f3f3}td:first-child,th:first-child{text-align:left}figure{margin:1em 0}
figcaption{font-size:.9em;color:#555}.note{background:#fff8e0;padding:.6em;border-left:4px solid #e0b000}
figure.half{display:inline-block;width:48%;margin:.3em;vertical-align:top}tr.failed td{background:#fdd}"""


# After loading, the page marks on <body> how many figures decoded and any script error, so a
# headless browser's DOM dump shows whether the report really renders (tests/test_report_browser.py).
_SELF_CHECK = """<script>
window.addEventListener('error', function (e) {
  document.body.setAttribute('data-script-errors', String(e.message || e)); });
window.addEventListener('load', function () {
  var imgs = document.querySelectorAll('figure img'), ok = 0;
  for (var i = 0; i < imgs.length; i++) { if (imgs[i].complete && imgs[i].naturalWidth > 0) ok++; }
  document.body.setAttribute('data-figures', String(imgs.length));
  document.body.setAttribute('data-figures-ok', String(ok)); });
</script>"""


def table(rows: list[dict], columns: list[str] | None = None, fmt: str = "{:.4g}",
          classes: list[str] | None = None) -> str:
    """Rows of dicts; floats formatted with ``fmt``, everything escaped; ``classes``: a CSS class a row
    (``"failed"`` shades it)."""
    if not rows:
        return "<p>(none)</p>"
    columns = columns or list(rows[0])
    head = "".join(f"<th>{html.escape(str(c))}</th>" for c in columns)

    def cell(v):
        if isinstance(v, float):
            return fmt.format(v)
        return html.escape(str(v))
    classes = classes or [""] * len(rows)
    body = "".join((f"<tr class='{html.escape(k)}'>" if k else "<tr>")
                   + "".join(f"<td>{cell(r.get(c, ''))}</td>" for c in columns) + "</tr>"
                   for r, k in zip(rows, classes, strict=True))
    return f"<table><tr>{head}</tr>{body}</table>"


def figure(path: str | Path, caption: str) -> str:
    return png_figure(Path(path).read_bytes(), caption, name=Path(path).stem)


def png_figure(png: bytes, caption: str, name: str = "", half: bool = False) -> str:
    """A PNG given as bytes (a figure never written to disk); ``half``: two side by side."""
    data = base64.b64encode(png).decode()
    cls = ' class="half"' if half else ""
    return (f'<figure{cls} data-figure="{html.escape(name)}"><img alt="{html.escape(caption)}" '
            f'src="data:image/png;base64,{data}" style="max-width:100%"><figcaption>{html.escape(caption)}'
            "</figcaption></figure>")


def write_report(path: str | Path, title: str, sections: list[tuple[str, str]], note: str | None = None,
                 intro: str = "") -> Path:
    """``sections``: (heading, HTML body) pairs; ``intro``: HTML before the first heading."""
    parts = [f"<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'><title>{html.escape(title)}</title>",
             f"<style>{_CSS}</style></head><body><h1>{html.escape(title)}</h1>",
             f"<p>judder {html.escape(__version__)}</p>"]
    if note:
        parts.append(f"<p class='note'>{html.escape(note)}</p>")
    if intro:
        parts.append(intro)
    for head, body in sections:
        parts.append(f"<h2>{html.escape(head)}</h2>{body}")
    parts.append(_SELF_CHECK)
    parts.append("</body></html>")
    write_text(path, "\n".join(parts))
    return Path(path)
