"""Local integration of fast internal states (issue 15): an element that solves its own states over
the step (Family.local; the nonlinear bushing's Bouc-Wen and Maxwell states) gives the discrete
solution of the global treatment, where the same BDF equations are in the global Newton."""

from __future__ import annotations

import numpy as np
import pytest

from judder.mbs.compile import compile_model
from judder.model.schema import Model
from judder.solve.simulate import SolverOptions, newton_workspace, simulate


def _one_bushing(with_bw=True, with_maxwell=True) -> Model:
    """A 20 kg block on one nonlinear bushing to ground, pushed by a sine force across its
    hysteresis (Bouc-Wen in x and y) and frequency-dependent (Maxwell) axial branch."""
    directions = {}
    if with_maxwell:
        directions["z"] = {"dynamic": {"a0": 5e4, "a1": 50.0, "b0": 1.0, "b1": 2e-3}}
        directions["rx"] = {"dynamic": {"a0": 500.0, "a1": 0.5, "b0": 1.0, "b1": 2e-3}}
    if with_bw:
        for d in ("x", "y"):
            directions[d] = {"bouc_wen": {"k": 5e4, "alpha": 0.5, "beta": 4e5, "gamma": 1e5, "n": 1.5}}
    return Model.model_validate({
        "name": "one_bushing", "gravity": [0, 0, -9.80665],
        "bodies": {"block": {"mass": 20.0, "inertia": [0.2, 0.3, 0.25], "com": [0, 0, 0]}},
        "inputs": {"push": {"dimension": "force", "signal": {"type": "sine", "amplitude": 300.0,
                                                             "frequency": 7.0}}},
        "elements": {
            "bush": {"type": "nonlinear_bushing", "i": "ground", "j": "block", "position": [0, 0, 0],
                     "stiffness": [2e5, 1.5e5, 3e5], "rot_stiffness": [2e3, 2e3, 1e3],
                     "damping": [200, 200, 300], "rot_damping": [2, 2, 1], "directions": directions},
            "push": {"type": "force", "body": "block", "point": [0, 0, 0.1], "direction": [1, 0.6, 0.4],
                     "input": "push"}},
        "sensors": {"block": {"type": "body", "body": "block"}}})


def _run(model, local, h=5e-4, t_end=0.6, accept_first=True):
    return simulate(model, t_end=t_end, step=h, output_rate=1 / h,
                    options=SolverOptions(local=local, accept_first=accept_first), store_states=True)


def test_local_states_leave_the_global_system():
    cm = compile_model(_one_bushing())
    assert len(cm.local_states) == 4      # Bouc-Wen z in x and y, Maxwell branches in z and rx
    nw_g, nw_l = newton_workspace(cm), newton_workspace(cm, local=True)
    assert nw_g.zblk.shape[0] == 1 and nw_l.zblk.shape[0] == 0
    assert list(nw_l.lidx) == list(cm.local_states)


@pytest.mark.parametrize("with_bw,with_maxwell", [(True, False), (False, True), (True, True)])
def test_local_equals_global_discrete_solution(with_bw, with_maxwell):
    """The same BDF2 equations solved two ways: differences at the Newton tolerance (1e-8 m a step,
    accumulating over the run to about 1e-5 of the motion), far below the step's own error (the h/2
    run differs by much more)."""
    model = _one_bushing(with_bw, with_maxwell)
    g, loc = _run(model, False), _run(model, True)
    half = _run(model, False, h=2.5e-4)
    x = "block.pos_x"
    amp = np.abs(g[x]).max()
    d_local = np.abs(loc[x] - g[x]).max()
    d_half = np.abs(half[x][::2] - g[x]).max()
    assert amp > 1e-4
    print(with_bw, with_maxwell, d_local / amp, d_half / amp)
    assert d_local < 5e-5 * amp, (d_local, amp)
    assert d_local < 0.05 * d_half, (d_local, d_half)
    # the internal states themselves (kept in y by the element's solution): within a few of the
    # global Newton's scale for them (1e-8), which the local solve (1e-13) is far inside; both
    # runs to the second iterate's stopping test (a first iterate taken on the last step's
    # contraction rate leaves up to one scale a step, which a hysteresis state sums: below)
    g, loc = _run(model, False, accept_first=False), _run(model, True, accept_first=False)
    cm = compile_model(model)
    for i in cm.local_states:
        name = f"state.{cm.state_names[i]}"
        assert np.abs(loc[name] - g[name]).max() < 5 * cm.sc[i], name


def test_first_iterate_acceptance_within_newton_error():
    """Newton stopping at its first iterate on the last step's contraction rate (the default)
    against always checking the second: the block's motion within 2e-5 of its amplitude and under
    2 % of the step's own error (the h/2 run's difference), the hysteresis states within 50 of
    their Newton scales, with 40 % fewer iterations."""
    model = _one_bushing(True, False)
    one, two = _run(model, False), _run(model, False, accept_first=False)
    half = _run(model, False, h=2.5e-4, accept_first=False)
    x = "block.pos_x"
    amp = np.abs(two[x]).max()
    d = np.abs(one[x] - two[x]).max()
    d_half = np.abs(half[x][::2] - two[x]).max()
    assert d < 2e-5 * amp and d < 0.02 * d_half, (d / amp, d / d_half)
    cm = compile_model(model)
    for i in cm.local_states:
        name = f"state.{cm.state_names[i]}"
        assert np.abs(one[name] - two[name]).max() < 50 * cm.sc[i], name
    it1, it2 = (r.metadata["stats"]["newton_iterations"] for r in (one, two))
    assert it1 < 0.6 * it2, (it1, it2)


def test_local_order_two():
    """Local integration keeps BDF2's order: the error against an h/8 reference falls by about 4 from
    h to h/2."""
    model = _one_bushing()
    ref = _run(model, True, h=2.5e-4 / 4, t_end=0.4)
    errs = []
    for h in (1e-3, 5e-4):
        r = _run(model, True, h=h, t_end=0.4)
        k = int(round(h / (2.5e-4 / 4)))
        errs.append(np.abs(r["block.pos_x"] - ref["block.pos_x"][::k]).max())
    ratio = errs[0] / errs[1]
    assert 3.0 < ratio < 5.5, (errs, ratio)
