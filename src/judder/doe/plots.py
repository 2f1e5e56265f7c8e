"""Plots for designed experiments, drawn and saved with the run report's helpers
(judder.report.figures: Agg canvas, no pyplot state, atomic writes)."""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from judder.io import atomic_write as _atomic_path
from judder.report.figures import new_figure as _report_figure
from judder.report.figures import save_figure


def new_figure(w: float = 6.4, h: float = 4.2) -> Figure:
    """The run report's figure (Agg canvas, constrained layout) at the study report's sizes."""
    return _report_figure((w, h), dpi=100)


def atomic_write(path, data: bytes) -> Path:
    """Bytes written through judder.io.atomic_write (fsync, temporary file removed on failure)."""
    with _atomic_path(path) as tmp:
        Path(tmp).write_bytes(data)
    return Path(path)


def png_bytes(fig: Figure) -> bytes:
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    return buf.getvalue()


def _slice_grid(rs, x: int, y: int, fixed, n: int, lim: float):
    k = len(rs.factor_names)
    base = np.zeros(k) if fixed is None else np.asarray(fixed, dtype=float).copy()
    g = np.linspace(-lim, lim, n)
    gx, gy = np.meshgrid(g, g)
    pts = np.tile(base, (n * n, 1))
    pts[:, x], pts[:, y] = gx.ravel(), gy.ravel()
    return gx, gy, rs.predict(pts).reshape(n, n)


def _axis_index(rs, a) -> int:
    return rs.factor_names.index(a) if isinstance(a, str) else int(a)


def contour_figure(
    rs,
    x=0,
    y=1,
    fixed=None,
    factors=None,
    lim: float = 1.0,
    n: int = 61,
    response: str = "response",
    points=None,
) -> Figure:
    """Contours of a fitted surface over factors x, y (others at ``fixed`` coded values, default 0).
    Axes in natural units when ``factors`` is given."""
    i, j = _axis_index(rs, x), _axis_index(rs, y)
    gx, gy, z = _slice_grid(rs, i, j, fixed, n, lim)
    if factors is not None:
        gx, gy = factors[i].to_natural(gx), factors[j].to_natural(gy)
    fig = new_figure(5.2, 4.4)
    ax = fig.add_subplot()
    cs = ax.contourf(gx, gy, z, levels=15, cmap="viridis")
    ax.contour(gx, gy, z, levels=15, colors="k", linewidths=0.4)
    fig.colorbar(cs, ax=ax, label=response)
    if points is not None:
        p = np.asarray(points, dtype=float)
        px, py = p[:, i], p[:, j]
        if factors is not None:
            px, py = factors[i].to_natural(px), factors[j].to_natural(py)
        ax.plot(px, py, "w*", ms=12, mec="k")

    def lab(m):
        f = factors[m] if factors is not None else None
        unit = f" [{f.unit}]" if f is not None and f.unit else (" [coded]" if f is None else "")
        return f"{rs.factor_names[m]}{unit}"

    ax.set_xlabel(lab(i))
    ax.set_ylabel(lab(j))
    ax.set_title(f"{response}: {rs.factor_names[i]} vs {rs.factor_names[j]}")
    return fig


def surface_figure(
    rs, x=0, y=1, fixed=None, lim: float = 1.0, n: int = 41, response: str = "response"
) -> Figure:
    i, j = _axis_index(rs, x), _axis_index(rs, y)
    gx, gy, z = _slice_grid(rs, i, j, fixed, n, lim)
    fig = new_figure(5.6, 4.6)
    ax = fig.add_subplot(projection="3d")
    ax.plot_surface(gx, gy, z, cmap="viridis", linewidth=0)
    ax.set_xlabel(f"{rs.factor_names[i]} [coded]")
    ax.set_ylabel(f"{rs.factor_names[j]} [coded]")
    ax.set_zlabel(response)
    return fig


def contour_plot(rs, path, **kw) -> Path:
    return save_figure(contour_figure(rs, **kw), path)


def surface_plot(rs, path, **kw) -> Path:
    return save_figure(surface_figure(rs, **kw), path)
