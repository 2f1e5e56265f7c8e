"""The Magic Formula tyre element in the multibody core: rolling, slip, statics, lift-off, standstill,
obstacles, mirror symmetry, friction and model files."""

import shutil

import numpy as np
import pytest

from judder.mbs.compile import compile_model
from judder.rigs.tire_dynamic import HUB_MASS, rig_model
from judder.solve.simulate import simulate
from judder.solve.statics import equilibrium
from judder.tire import data_dir, default_tire_path, load_tir
from judder.tire.mf import evaluate

TIR = default_tire_path()
TIR61 = data_dir() / "MagicFormula61_Paramerters.tir"
P = load_tir(TIR)
G = 9.80665
KEYS = ("Fx", "Fy", "Fz", "Mx", "My", "Mz", "kappa", "alpha", "gamma", "vx", "omega", "Re", "Rl", "deflection")


def tire_out(cm, y, t=0.0, name="tire"):
    e = next(x for x in cm.elements if x.name == name)
    return dict(zip(e.output_names, cm.element_outputs(t, y)[e.outputs]))


def last(res):
    return {k: float(res[f"tire.{k}"][-1]) for k in KEYS}


def run(model, t_end, step=2e-4, rate=1000.0, y0=None, **kw):
    cm = compile_model(model)
    y0 = equilibrium(cm, keep_velocity=True).y if y0 is None else y0
    return cm, simulate(cm, t_end=t_end, step=step, output_rate=rate, y0=y0, **kw)


def test_free_rolling_wheel_rolls_at_the_effective_radius_with_rolling_resistance_only():
    _, res = run(rig_model(TIR, speed=20.0, fz=4000.0)[0], 0.3)
    o = last(res)
    assert o["vx"] == pytest.approx(20.0, rel=1e-5)
    assert o["omega"] * o["Re"] == pytest.approx(o["vx"], rel=1.5e-3)
    # the only longitudinal force balances the rolling-resistance moment about the axle
    assert o["My"] < 0 and o["Fx"] == pytest.approx(o["My"] / o["Rl"], rel=0.01)
    ref = evaluate(P, fz=o["Fz"], vx=o["vx"])
    assert o["kappa"] == pytest.approx(o["Fx"] / ref["Kxk"], rel=0.02)
    assert abs(o["Fy"]) < 1e-6 and abs(o["Mz"]) < 1e-6
    assert np.ptp(res["tire.omega"][-50:]) < 1e-6 * o["omega"]       # spin settled


@pytest.mark.parametrize("slip", ["steady", "transient"])
def test_locked_wheel_force_equals_the_steady_magic_formula(slip):
    _, res = run(rig_model(TIR, speed=10.0, fz=4000.0, bearing="fixed", slip=slip)[0], 0.15)
    o = last(res)
    assert abs(o["omega"]) < 1e-9
    assert o["kappa"] == pytest.approx(-1.0, abs=1e-6 if slip == "steady" else 1e-3)
    ref = evaluate(P, fz=o["Fz"], kappa=-1.0, vx=o["vx"], omega=o["omega"])
    assert o["Fx"] == pytest.approx(float(ref["Fx"]), rel=1e-4)
    assert o["My"] == pytest.approx(float(ref["My"]), rel=1e-4)
    assert o["Fx"] < -0.5 * o["Fz"]          # sliding friction against the motion


def test_driven_wheel_steady_state_equals_the_magic_formula_at_its_kinematic_slip():
    T = 400.0
    _, res = run(rig_model(TIR, speed=15.0, fz=4000.0, drive_torque=T)[0], 0.5, store_states=True)
    o = last(res)
    om = float(res["state.wheel.w_y"][-1])
    assert o["omega"] == pytest.approx(om, rel=1e-9)
    re = float(evaluate(P, fz=o["Fz"], vx=o["vx"], omega=om)["Re"])
    kappa_kin = -(o["vx"] - om * re) / abs(o["vx"])
    assert o["kappa"] == pytest.approx(kappa_kin, rel=1e-4)
    assert 0.01 < o["kappa"] < 0.1
    ref = evaluate(P, fz=o["Fz"], kappa=o["kappa"], vx=o["vx"], omega=om)
    for k in ("Fx", "My", "Mz"):
        assert o[k] == pytest.approx(float(ref[k]), rel=1e-6, abs=1e-9)
    # moments about the axle: drive torque = Fx Rl - My
    assert o["Fx"] * o["Rl"] - o["My"] == pytest.approx(T, rel=2e-3)


def _resting(tir=TIR, slip="transient"):
    model, _ = rig_model(tir, speed=0.0, fz=0.0, hub="load", gravity=True, slip=slip)
    cm = compile_model(model)
    return cm, equilibrium(cm)


def test_static_deflection_is_weight_over_vertical_stiffness():
    cm, st = _resting()
    assert st.success
    o = tire_out(cm, st.y)
    W = (P["MASS"] + HUB_MASS) * G
    assert o["Fz"] == pytest.approx(W, rel=1e-6)
    assert o["deflection"] == pytest.approx(W / P["VERTICAL_STIFFNESS"], rel=1e-6)   # Q_FZ2 = 0: linear
    assert o["Rl"] == pytest.approx(st.y[cm.body_slice("wheel")][2], abs=1e-12)
    assert abs(o["Fx"]) < 1e-2 and abs(o["Fy"]) < 1e-2      # contact-patch states: free at rest


def test_static_deflection_follows_the_files_load_deflection_relation():
    P61 = load_tir(TIR61)
    cm, st = _resting(TIR61)
    o = tire_out(cm, st.y)
    W = (P61["MASS"] + HUB_MASS) * G
    assert o["Fz"] == pytest.approx(W, rel=1e-6)
    assert o["deflection"] == pytest.approx(float(evaluate(P61, fz=W, vx=0.0, omega=0.0)["rho"]), rel=1e-6)
    assert o["deflection"] != pytest.approx(W / P61["VERTICAL_STIFFNESS"], rel=1e-3)   # Q_FZ2 != 0


def test_lifted_wheel_carries_no_load_and_lands_without_adhesion():
    cm, st = _resting()
    y = st.y.copy()
    for b in ("hub", "wheel"):
        y[cm.body_slice(b).start + 2] += 0.02
    o = tire_out(cm, y)
    assert o["deflection"] < 0
    assert all(o[k] == 0.0 for k in ("Fx", "Fy", "Fz", "Mx", "My", "Mz"))
    yd = cm.f(0.0, y)
    mw, mh = P["MASS"], HUB_MASS      # the bearing's preload makes the two accelerate differently
    az = (mw * yd[cm.body_slice("wheel").start + 9] + mh * yd[cm.body_slice("hub").start + 9]) / (mw + mh)
    assert az == pytest.approx(-G, rel=1e-9)
    res = simulate(cm, t_end=0.3, step=1e-4, output_rate=2000, y0=y)
    fz = res["tire.Fz"]
    assert np.all(np.isfinite(fz)) and fz.min() >= 0.0
    assert np.any(fz[: len(fz) // 4] == 0.0) and fz.max() > (P["MASS"] + HUB_MASS) * G


@pytest.mark.parametrize("slip", ["transient", "steady"])
def test_wheel_at_rest_under_gravity_stays_at_rest(slip):
    cm, st = _resting(slip=slip)
    res = simulate(cm, t_end=1.0, step=1e-3, output_rate=100, y0=st.y, store_states=True)
    W = (P["MASS"] + HUB_MASS) * G
    assert np.max(np.abs(res["state.wheel.w_y"])) < 1e-9
    assert np.ptp(res["state.wheel.r_z"]) < 1e-9
    assert np.allclose(res["tire.Fz"], W, rtol=1e-6)
    assert np.max(np.abs(res["tire.Fx"])) < 1e-2 and np.max(np.abs(res["tire.Fy"])) < 1e-2
    # dropped from 2 mm: finite forces, settles back on the tyre
    y = st.y.copy()
    for b in ("hub", "wheel"):
        y[cm.body_slice(b).start + 2] += 0.002
    res = simulate(cm, t_end=1.0, step=1e-3, output_rate=1000, y0=y)
    assert all(np.all(np.isfinite(res[f"tire.{k}"])) for k in KEYS)
    assert np.mean(res["tire.Fz"][-500:]) == pytest.approx(W, rel=0.02)    # lightly damped hop


def test_cleat_gives_a_vertical_force_peak_where_it_passes_under_the_wheel():
    H, x0, L = 0.01, 0.5, 0.02
    road = {"type": "obstacles", "obstacles": [{"kind": "cleat", "position": x0, "height": H, "length": L}]}
    _, res = run(rig_model(TIR, speed=10.0, fz=4000.0, road=road)[0], 0.1, step=1e-4, rate=10000)
    fz, s = res["tire.Fz"], res["tire.s"]
    k = int(np.argmax(fz))
    assert x0 - 0.005 < s[k] < x0 + L + 0.005    # single point: the peak is on the steep flank
    assert fz[k] - fz[0] > 0.8 * P["VERTICAL_STIFFNESS"] * H
    assert fz[-1] == pytest.approx(fz[0], rel=1e-3) and np.all(np.abs(fz[s < x0 - 0.01] - fz[0]) < 1.0)


def test_ledge_gives_a_force_spike_at_its_position():
    x0 = 0.5
    road = {"type": "obstacles", "obstacles": [{"kind": "ledge", "position": x0, "height": 0.01}]}
    _, res = run(rig_model(TIR, speed=10.0, fz=4000.0, hub="load", road=road)[0], 0.25, step=1e-4, rate=10000)
    fz, s = res["tire.Fz"], res["tire.s"]
    first = s[np.flatnonzero(fz > fz[0] + 500.0)[0]]
    assert first == pytest.approx(x0, abs=0.01)
    k = int(np.argmax(fz))
    assert fz[k] > 1.3 * 4000.0 and x0 - 0.01 < s[k] < x0 + 0.05
    assert np.all(np.abs(fz[s < x0 - 0.01] - 4000.0) < 20.0)
    assert np.mean(fz[-1000:]) == pytest.approx(4000.0, rel=0.05)   # back to the load, on the upper level


def _pair(tir, **tire):
    """Outputs and accelerations at the design state of a left and a mirrored right wheel."""
    out = []
    for axis in ((0.03, 1.0, -0.02), (0.03, -1.0, -0.02)):
        model, _ = rig_model(tir, speed=20.0, fz=5000.0, slip="steady", spin_axis=axis, tire=tire)
        cm = compile_model(model)
        yd = cm.f(0.0, cm.y0)[cm.body_slice("wheel")]
        out.append((tire_out(cm, cm.y0), yd[7:10], yd[10:13]))
    return out


def test_left_and_right_tyres_give_mirrored_forces():
    (oL, aL, wL), (oR, aR, wR) = _pair(TIR61)      # asymmetric file, TYRESIDE = RIGHT
    assert abs(oL["Fy"]) > 100.0 and abs(oL["gamma"]) > 0.01 and abs(oL["alpha"]) > 0.01
    for k in ("Fy", "Mx", "Mz", "alpha", "gamma"):
        assert oR[k] == pytest.approx(-oL[k], rel=1e-9), k
    for k in ("Fx", "Fz", "My", "kappa", "omega", "Rl"):
        assert oR[k] == pytest.approx(oL[k], rel=1e-9), k
    assert aR == pytest.approx(aL * np.array([1, -1, 1]), rel=1e-9, abs=1e-9)     # forces: polar
    assert wR == pytest.approx(wL * np.array([-1, 1, -1]), rel=1e-9, abs=1e-9)    # moments: axial
    (nL, _, _), (nR, _, _) = _pair(TIR61, mirror_side=False)
    assert abs(nR["Fy"] + nL["Fy"]) > 1.0        # conicity and ply-steer are not mirror images


def test_friction_scale_and_friction_map_scale_the_peak_friction():
    vals = {}
    for name, tire in (("one", {}), ("half", {"friction": 0.5}),
                       ("map", {"road": {"type": "flat", "velocity": [-10, 0, 0],
                                         "friction": {"x": [-5.0, 5.0], "mu": [0.4, 0.4]}}})):
        model, _ = rig_model(TIR, speed=10.0, fz=4000.0, bearing="fixed", slip="steady", tire=tire)
        cm = compile_model(model)
        vals[name] = tire_out(cm, cm.y0)
    o = vals["one"]
    for name, mu in (("half", 0.5), ("map", 0.4)):
        ref = evaluate(P.replace(LMUX=mu, LMUY=mu), fz=vals[name]["Fz"], kappa=-1.0, vx=10.0, omega=0.0)
        assert vals[name]["Fx"] == pytest.approx(float(ref["Fx"]), rel=1e-9)
        assert vals[name]["Fx"] / o["Fx"] == pytest.approx(mu, rel=0.1)   # B = K/(CD) changes too


def test_tyre_from_a_model_file_with_property_files(tmp_path):
    from judder.model.load import model_from_dict
    shutil.copy(TIR, tmp_path / "front.tir")
    (tmp_path / "track.csv").write_text("x [m],z [mm]\n-10,0\n10,0\n")
    model, _ = rig_model(TIR, speed=0.0, fz=0.0, hub="load", gravity=True)
    d = model.model_dump(mode="json")
    d["elements"]["tire"] = {"type": "tire", "wheel": "wheel", "tir": {"file": "front.tir"},
                             "center": d["bodies"]["wheel"]["com"],
                             "road": {"type": "profile", "profile": {"file": "track.csv"}}}
    m2 = model_from_dict(d, file=tmp_path / "model.yaml")
    assert m2.elements["tire"].tir == str((tmp_path / "front.tir").resolve())
    cm = compile_model(m2)
    st = equilibrium(cm)
    assert tire_out(cm, st.y)["Fz"] == pytest.approx((P["MASS"] + HUB_MASS) * G, rel=1e-6)
    from judder.errors import ModelError
    d["elements"]["tire"]["tir"] = {"file": "missing.tir"}
    with pytest.raises(ModelError, match="missing.tir"):
        model_from_dict(d, file=tmp_path / "model.yaml")


def test_mirror_table_flips_the_spin_axis():
    from judder.model.mirror import mirror_entry
    from judder.model.yamlio import SourceMap
    e = {"type": "tire", "wheel": "w", "tir": "x.tir", "center": [1.2, 0.75, 0.3], "spin_axis": [0, 1, 0]}
    mirror_entry("elements", e, SourceMap(), ("elements", "t"), None)
    assert e["spin_axis"] == [0, -1, 0] and e["center"] == [1.2, -0.75, 0.3]


def test_bad_geometry_is_refused():
    from judder.errors import ModelError
    model, _ = rig_model(TIR, speed=0.0, fz=0.0, hub="load", tire={"spin_axis": [0, 0, 1]})
    with pytest.raises(ModelError, match="spin axis"):
        compile_model(model)
