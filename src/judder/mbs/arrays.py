"""Named structures of the compiled model that the compiled code reads (typed NamedTuples: Numba
compiles attribute access on them to the same code as a positional tuple, and Python code reads
them by name instead of by offset)."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np


class ModelArrays(NamedTuple):
    """``CompiledModel.M``: everything the right-hand side reads besides the state and the inputs."""
    nb: int                   # bodies (ground is row nb of the body arrays)
    bodies: np.ndarray        # (nb + 1, NBP) mass, inertia (body axes), inverse inertia
    gravity: np.ndarray       # (3,)
    ip: np.ndarray            # (elements, wi) int rows, COMMON columns first
    fp: np.ndarray            # (elements, wf) float rows
    tab: np.ndarray           # every element's tables (splines), addressed by offsets in ip
    rng: np.ndarray           # (families, 2) row range of each family in ip/fp
    sig_kind: np.ndarray      # (inputs, k) signal type and integer parameters per input
    sig_par: np.ndarray       # (inputs, k) signal float parameters (a held input: kind 0, value)
    sig_tab: np.ndarray       # signal tables


class JacobianGroups(NamedTuple):
    """``CompiledModel.JG``: the sub-models of the grouped finite-difference Jacobian."""
    ip: np.ndarray            # element rows of every group, concatenated
    fp: np.ndarray
    rng: np.ndarray           # (groups, families, 2) row ranges of each group's families
    gptr: np.ndarray          # group g's columns: gcols[gptr[g]:gptr[g + 1]]
    gcols: np.ndarray
    gbptr: np.ndarray         # group g's bodies (kinematics recomputed): gbidx[gbptr[g]:gbptr[g + 1]]
    gbidx: np.ndarray
    tq: np.ndarray            # (m, 2) output indices of q and q' of each tracked law (CompiledModel.tangents)
    TA: np.ndarray            # (m, 2, n) their derivatives dq/dy, dq'/dy, written by the grouped Jacobian
