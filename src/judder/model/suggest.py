"""Suggestions for a mistyped name (kept apart from ``judder.model.errors`` so that the overrides,
which that module uses, can import it without a cycle)."""

from __future__ import annotations

import difflib
from typing import Iterable


def did_you_mean(word: str, candidates: Iterable[str]) -> str:
    """`` (did you mean 'x'?)`` or ``" (one of: a, b, c)"`` or ``""``."""
    cands = sorted({str(c) for c in candidates})
    close = difflib.get_close_matches(str(word), cands, n=3, cutoff=0.6)
    if close:
        return " (did you mean " + " or ".join(repr(c) for c in close) + "?)"
    if 0 < len(cands) <= 12:
        return " (one of: " + ", ".join(cands) + ")"
    return ""
