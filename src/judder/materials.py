"""Elastomer relations used to turn bush hardness into stiffness.

Gent's relation (A. N. Gent, 1958) between Shore A hardness ``S`` and Young's modulus ``E``:

    E [MPa] = 0.0981 * (56 + 7.62336 S) / (0.137505 * (254 - 2.54 S))

A bush's stiffness is proportional to its rubber's modulus for a fixed geometry, so a change of
hardness from ``S_ref`` to ``S`` multiplies the stiffness by ``E(S) / E(S_ref)``. The relation is an
empirical fit; it diverges as S -> 100 and is meant for the usual 30-90 Shore A range of bushes.
"""

from __future__ import annotations

import numpy as np

from judder.errors import ModelError


def _check_shore(S, what: str) -> np.ndarray:
    s = np.asarray(S, dtype=float)
    if not np.all(np.isfinite(s)) or np.any(s <= 0.0) or np.any(s >= 100.0):
        bad = s[~((s > 0.0) & (s < 100.0))] if s.ndim else s
        raise ModelError(
            f"Shore A hardness must lie in (0, 100), got {np.ravel(bad)[:3].tolist()}", field=what
        )
    return s


def gent_youngs_modulus(S):
    """Young's modulus in MPa (float or array) for Shore A hardness ``S`` by Gent's relation."""
    s = _check_shore(S, "hardness")
    e = 0.0981 * (56.0 + 7.62336 * s) / (0.137505 * (254.0 - 2.54 * s))
    return float(e) if e.ndim == 0 else e


def hardness_stiffness_factor(S, S_ref):
    """Stiffness multiplier E(S)/E(S_ref) for a bush whose rubber goes from S_ref to S Shore A."""
    _check_shore(S_ref, "reference hardness")
    return gent_youngs_modulus(S) / gent_youngs_modulus(S_ref)
