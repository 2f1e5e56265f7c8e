"""Sampled-data controllers in the time loop (a driver, a speed controller)."""

import numpy as np
import pytest

from judder.errors import ModelError
from judder.mbs.compile import compile_model
from judder.model.schema import Model
from judder.solve.simulate import simulate


def _cart():
    return Model.model_validate({
        "gravity": [0, 0, 0],
        "bodies": {"cart": {"mass": 10.0, "inertia": [1, 1, 1], "com": [0, 0, 0]}},
        "inputs": {"push": {"dimension": "force"}},
        "elements": {"rail": {"type": "joint", "kind": "translational", "i": "ground", "j": "cart",
                              "position": [0, 0, 0], "orientation": {"z_axis": [1, 0, 0]}},
                     "motor": {"type": "force", "body": "cart", "point": [0, 0, 0], "direction": [1, 0, 0],
                               "input": "push"}},
        "sensors": {"cart": {"type": "marker", "body": "cart", "point": [0, 0, 0], "quantities": ["vel"]}}})


class SpeedP:
    dt = 0.01

    def __init__(self, v_ref, gain):
        self.v_ref, self.gain = v_ref, gain

    def __call__(self, t, y, cm):
        return {"push": self.gain * (self.v_ref - y[7])}


def test_p_controller_tracks_speed_and_holds_between_samples():
    cm = compile_model(_cart())
    res = simulate(cm, t_end=2.0, step=1e-3, output_rate=1000, controller=SpeedP(1.5, 50.0))
    v = res["cart.vel_x"]
    # continuous closed loop: v = 1.5 (1 - exp(-t K/m)); sampling at 100 Hz changes it little
    assert abs(v[-1] - 1.5) < 1e-3
    k = np.searchsorted(res.t, 0.5)
    assert abs(v[k] - 1.5 * (1 - np.exp(-0.5 * 50 / 10))) < 0.02
    u = res["control.push"]
    steps = np.flatnonzero(np.abs(np.diff(u)) > 0)
    assert np.all(np.diff(steps) % 10 == 0)          # held for 10 output samples (10 ms)
    # the model's own signal comes back afterwards
    assert cm.M.sig_par[0, 0] == 0.0


def test_controller_period_must_fit_the_output_grid():
    cm = compile_model(_cart())
    c = SpeedP(1.0, 1.0)
    c.dt = 0.0125
    with pytest.raises(ModelError):
        simulate(cm, t_end=0.1, step=1e-3, output_rate=100, controller=c)
