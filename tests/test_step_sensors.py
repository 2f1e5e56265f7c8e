"""The sensors after a step (kernels.sensors_step): only the families whose outputs a sensor reads
are evaluated, and the bodies' accelerations come from the integration formula (NW.vdot)."""

from __future__ import annotations

import numpy as np

from judder.maneuvers.base import _compiled_nominal
from judder.maneuvers.judder_braking import judder_braking
from judder.solve.simulate import newton_workspace


def test_sensed_families_alone_give_every_channel_of_the_full_evaluation():
    cm = _compiled_nominal(judder_braking(), None)
    code = cm.code
    rng = np.random.default_rng(7)
    y = cm.y0 + rng.standard_normal(cm.n) * cm.sc * 1e4     # off the start, so forces are not zero
    for b in range(cm.nb):                                   # (unit quaternions)
        q = y[13 * b + 3:13 * b + 7]
        q /= np.linalg.norm(q)
    du = np.zeros(0)
    W = cm.work()
    f = np.empty(cm.n)
    full = np.empty(len(cm.channel_names))
    code.sensors_eval(0.3, y, cm.M, W, du, f, cm.chi, cm.chf, full)
    NW = newton_workspace(cm)
    assert 0 < NW.fsel.sum() < len(NW.fsel)                  # some families are left out
    NW.vdot[:] = f                                           # the formula's rates equal to f here
    part = np.empty_like(full)
    code.sensors_step(0.3, y, cm.M, cm.work(), du, np.empty(cm.n), cm.chi, cm.chf, part, NW)
    assert np.array_equal(part, full)
    # the accelerations are the formula's: other rates in vdot show in the acceleration channels only
    NW.vdot[:] = f + 1.0
    moved = np.empty_like(full)
    code.sensors_step(0.3, y, cm.M, cm.work(), du, np.empty(cm.n), cm.chi, cm.chf, moved, NW)
    acc = np.array([k in (2, 4) for k in cm.chi[:, 0]])
    assert np.all(moved[acc] != full[acc]) and np.array_equal(moved[~acc], full[~acc])
