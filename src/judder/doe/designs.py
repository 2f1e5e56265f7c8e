"""Experimental designs in coded units, every run labelled by its point type.

Two-level designs come from pyDOE3 where its output is fine as a set of rows (Plackett-Burman,
fractional generators, Box-Behnken, LHS). The central composite design is built here from its parts
because pyDOE3 has no numeric alpha and its row order has changed between versions: code must never
rely on row order, only on the ``point_type`` labels.

Orthogonal alpha. With F factorial points (+-1), 2k axial points (+-alpha) and n0 centre points,
N = F + 2k + n0. Every square column x_i^2 has sum F + 2 alpha^2 and, for i != j,
sum x_i^2 x_j^2 = F. After centring, two square columns are orthogonal when
F - (F + 2 alpha^2)^2 / N = 0, i.e.  alpha = sqrt((sqrt(F N) - F) / 2).
For k = 4, F = 16, n0 = 1: N = 25, sqrt(400) = 20, alpha = sqrt(2) -- paper J's 1.414.
Rotatable alpha is F^(1/4) (= 2 for k = 4).
"""

from __future__ import annotations

import itertools
import math
import string
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

from judder.errors import ModelError


def _pydoe():
    """pyDOE3, imported on the first design that needs it (about 1 s to import: not for --help)."""
    import pyDOE3

    return pyDOE3


def _names(factors) -> list[str]:
    if isinstance(factors, int):
        if factors < 1:
            raise ModelError("a design needs at least one factor")
        return (
            list(string.ascii_uppercase[:factors]) if factors <= 26 else [f"x{i + 1}" for i in range(factors)]
        )
    return [getattr(f, "name", f) for f in factors]


@dataclass
class Design:
    """A design: ``coded`` (n, k), ``point_type`` per run, ``factor_names``, ``alpha`` and a note."""

    kind: str
    coded: np.ndarray
    point_type: list[str]
    factor_names: list[str]
    alpha: float | None = None
    note: str = ""
    meta: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        self.coded = np.atleast_2d(np.asarray(self.coded, dtype=float))
        if len(self.point_type) != self.coded.shape[0] or len(self.factor_names) != self.coded.shape[1]:
            raise ValueError("design shape does not match its labels")

    @property
    def n_runs(self) -> int:
        return self.coded.shape[0]

    @property
    def k(self) -> int:
        return self.coded.shape[1]

    def count(self, point_type: str) -> int:
        return sum(1 for p in self.point_type if p == point_type)

    def to_frame(self):
        import pandas as pd

        df = pd.DataFrame(self.coded, columns=self.factor_names)
        df.insert(0, "point_type", self.point_type)
        df.index = pd.RangeIndex(1, self.n_runs + 1, name="run")
        return df

    def to_natural(self, factors):
        """DataFrame of natural values (factor units), with the point type of each run."""
        import pandas as pd

        from judder.doe.factors import to_natural

        if [f.name for f in factors] != self.factor_names:
            raise ModelError(f"factors {[f.name for f in factors]} do not match design {self.factor_names}")
        df = pd.DataFrame(to_natural(self.coded, factors), columns=self.factor_names)
        df.insert(0, "point_type", self.point_type)
        df.index = pd.RangeIndex(1, self.n_runs + 1, name="run")
        return df

    def to_dict(self) -> dict:
        return {
            "kind": self.kind,
            "factor_names": self.factor_names,
            "alpha": self.alpha,
            "note": self.note,
            "point_type": list(self.point_type),
            "coded": self.coded.tolist(),
            "meta": self.meta,
        }

    @classmethod
    def from_dict(cls, d: dict) -> "Design":
        return cls(
            kind=d["kind"],
            coded=np.asarray(d["coded"], dtype=float),
            point_type=list(d["point_type"]),
            factor_names=list(d["factor_names"]),
            alpha=d.get("alpha"),
            note=d.get("note", ""),
            meta=d.get("meta", {}),
        )


def _two_level_full(k: int) -> np.ndarray:
    # Yates standard order (first factor alternates fastest); built here so it never changes.
    return np.array([[(1.0 if (i >> j) & 1 else -1.0) for j in range(k)] for i in range(2**k)])


def full_factorial(factors) -> Design:
    names = _names(factors)
    x = _two_level_full(len(names))
    return Design(
        "full_factorial",
        x,
        ["factorial"] * len(x),
        names,
        note=f"2^{len(names)} full factorial, {len(x)} runs",
    )


def fractional_factorial(factors, generators: str | None = None, resolution: int | None = None) -> Design:
    """2^(k-p) design from a generator string (``"a b c abc"``) or a minimum resolution."""
    names = _names(factors)
    try:
        if generators:
            x = _pydoe().fracfact(generators)
        elif resolution:
            x = _pydoe().fracfact_by_res(len(names), resolution)
        else:
            raise ModelError("a fractional factorial needs generators or a resolution")
    except ValueError as exc:
        raise ModelError(f"fractional factorial for {len(names)} factors: {exc}") from None
    if x.shape[1] != len(names):
        raise ModelError(f"generators give {x.shape[1]} columns for {len(names)} factors")
    return Design(
        "fractional_factorial",
        x,
        ["factorial"] * len(x),
        names,
        note=f"2^({len(names)}-p) fractional factorial, {len(x)} runs"
        + (f", generators '{generators}'" if generators else f", resolution {resolution}"),
        meta={"generators": generators, "resolution": resolution},
    )


def plackett_burman(factors) -> Design:
    names = _names(factors)
    x = _pydoe().pbdesign(len(names))
    return Design(
        "plackett_burman",
        x,
        ["factorial"] * len(x),
        names,
        note=f"Plackett-Burman, {len(names)} factors in {len(x)} runs (main effects only; "
        f"{len(x) - 1 - len(names)} df left for error)",
    )


def orthogonal_alpha(n_factorial: int, k: int, n_centre: int) -> float:
    """alpha making the centred square columns of a CCD orthogonal (see module docstring)."""
    n = n_factorial + 2 * k + n_centre
    return math.sqrt((math.sqrt(n_factorial * n) - n_factorial) / 2.0)


def rotatable_alpha(n_factorial: int) -> float:
    return n_factorial**0.25


def central_composite(
    factors, alpha="orthogonal", face: str = "circumscribed", center: int = 1, generators: str | None = None
) -> Design:
    """Central composite design: factorial cube (full or from ``generators``), 2k axial, centres.

    ``face``: 'circumscribed' (axial at +-alpha outside the cube), 'faced' (alpha = 1) or 'inscribed'
    (the circumscribed design shrunk so the axial points sit at +-1). ``alpha``: a number,
    'orthogonal' or 'rotatable'.
    """
    names = _names(factors)
    k = len(names)
    if k < 2:
        raise ModelError("a central composite design needs at least two factors")
    if center < 0:
        raise ModelError("the number of centre points cannot be negative")
    cube = _pydoe().fracfact(generators) if generators else _two_level_full(k)
    if cube.shape[1] != k:
        raise ModelError(f"generators give {cube.shape[1]} columns for {k} factors")
    nf = len(cube)
    n = nf + 2 * k + center
    if face == "faced":
        a, why = 1.0, "face-centred: axial points on the cube faces (alpha = 1), three levels per factor"
    elif isinstance(alpha, str):
        if alpha == "orthogonal":
            a = orthogonal_alpha(nf, k, center)
            why = (
                f"orthogonal alpha = sqrt((sqrt(F*N) - F)/2) with F = {nf} factorial, N = {n} runs "
                f"-> {a:.4f}: the centred square columns are orthogonal"
            )
            if k == 4 and nf == 16 and center == 1:
                why += " (k = 4 with one centre point gives sqrt(2) = 1.414, paper J's design)"
        elif alpha == "rotatable":
            a = rotatable_alpha(nf)
            why = (f"rotatable alpha = F^(1/4) with F = {nf} -> {a:.4f}: "
                   "prediction variance depends on radius only")
        else:
            raise ModelError(f"alpha must be a number, 'orthogonal' or 'rotatable', not {alpha!r}")
    else:
        a = float(alpha)
        if not a > 0:
            raise ModelError("alpha must be positive")
        why = f"alpha = {a:g} given"
        ao = orthogonal_alpha(nf, k, center)
        if abs(a - ao) < 5e-4 * ao + 1e-3:
            why += f" (the orthogonal value for {center} centre point(s) is {ao:.4f})"
    axial = np.zeros((2 * k, k))
    for i in range(k):
        axial[2 * i, i], axial[2 * i + 1, i] = -a, a
    x = np.vstack([cube, axial, np.zeros((center, k))])
    types = ["factorial"] * nf + ["axial"] * (2 * k) + ["centre"] * center
    if face == "inscribed":
        x = x / a
        why += f"; inscribed: scaled by 1/alpha so axial points are at +-1, cube at +-{1 / a:.4f}"
    elif face not in ("circumscribed", "faced"):
        raise ModelError(f"face must be 'circumscribed', 'faced' or 'inscribed', not {face!r}")
    note = f"central composite ({face}), {nf} factorial + {2 * k} axial + {center} centre = {n} runs; {why}"
    return Design(
        "central_composite",
        x,
        types,
        names,
        alpha=a,
        note=note,
        meta={"face": face, "center": center, "generators": generators},
    )


def box_behnken(factors, center: int = 1) -> Design:
    names = _names(factors)
    if len(names) < 3:
        raise ModelError("a Box-Behnken design needs at least three factors")
    edges = _pydoe().bbdesign(len(names), center=1)
    edges = edges[np.any(edges != 0, axis=1)]  # our own centre count, whatever pyDOE3's default
    x = np.vstack([edges, np.zeros((max(center, 0), len(names)))])
    types = ["centre" if not np.any(r) else "edge" for r in x]
    return Design(
        "box_behnken",
        x,
        types,
        names,
        note=f"Box-Behnken, {len(x)} runs: mid-edge points of the cube and {types.count('centre')} centre",
    )


def latin_hypercube(factors, n_runs: int, seed: int = 0, criterion: str | None = "maximin") -> Design:
    """Latin hypercube in the coded cube [-1, 1]^k, reproducible with ``seed``."""
    names = _names(factors)
    u = _pydoe().lhs(len(names), samples=n_runs, criterion=criterion, seed=seed)
    return Design(
        "latin_hypercube",
        2.0 * u - 1.0,
        ["lhs"] * n_runs,
        names,
        note=f"Latin hypercube, {n_runs} runs, seed {seed}, criterion {criterion}",
        meta={"seed": seed, "criterion": criterion},
    )


def make_design(kind: str, factors, **options) -> Design:
    """Build a design by name (as a study file or the CLI names it)."""
    builders = {
        "full_factorial": full_factorial,
        "fractional_factorial": fractional_factorial,
        "plackett_burman": plackett_burman,
        "ccd": central_composite,
        "central_composite": central_composite,
        "box_behnken": box_behnken,
        "latin_hypercube": latin_hypercube,
        "lhs": latin_hypercube,
    }
    if kind not in builders:
        raise ModelError(f"unknown design {kind!r}; use one of {', '.join(sorted(builders))}")
    try:
        return builders[kind](factors, **options)
    except TypeError as exc:
        raise ModelError(f"bad options for design {kind!r}: {exc}") from None


def term_orthogonality(design: Design) -> float:
    """Largest |correlation| between centred square columns (0 for an orthogonal CCD)."""
    sq = design.coded**2
    sq = sq - sq.mean(axis=0)
    worst = 0.0
    for i, j in itertools.combinations(range(design.k), 2):
        d = np.linalg.norm(sq[:, i]) * np.linalg.norm(sq[:, j])
        if d > 0:
            worst = max(worst, abs(sq[:, i] @ sq[:, j]) / d)
    return worst


__all__: Sequence[str] = [
    "Design",
    "full_factorial",
    "fractional_factorial",
    "plackett_burman",
    "central_composite",
    "box_behnken",
    "latin_hypercube",
    "make_design",
    "orthogonal_alpha",
    "rotatable_alpha",
    "term_orthogonality",
]
