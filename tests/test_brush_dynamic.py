"""The brush contact in time (``tire_brush``, BRIT) on the dynamic tyre rig, against its stationary
twin BRST on the same grid, the closed-form transient of the brush (Pacejka, *Tire and Vehicle
Dynamics*, ch. 3 and 7), a locked wheel and a cleat."""

import math

import numpy as np
import pytest

from judder.mbs.compile import compile_model
from judder.rigs.tire_dynamic import _settle, cleat, rig_model
from judder.solve.simulate import simulate
from judder.tire import brst, default_tire_path
from judder.tire.brush_file import load_brush

BOOK = str(default_tire_path()).replace(".tir", ".brush.yaml")   # fitted: falling friction, 3 rows
THEORY = """type: brush_ring
unloaded_radius: 0.3 m
ring: rigid
brush: {half_length: 0.07 m, stiffness: [3.0e7, 2.0e7], pressure: parabolic, elements: 100}
friction: {static: 1.0, sliding: 1.0}
vertical: {stiffness: 200 kN/m}
"""


def _run(f, t_end, step, **kw):
    model, _ = rig_model(f, **kw)
    cm = compile_model(model)
    return simulate(cm, t_end=t_end, step=step, output_rate=min(1.0 / step, 20000.0), y0=_settle(cm),
                    progress=False)


@pytest.mark.parametrize("alpha_deg, drive, gamma_deg", [(0.0, 250.0, 0.0), (3.0, 0.0, 0.0),
                                                          (2.0, -400.0, 0.0), (1.0, 0.0, 3.0)])
def test_steady_state_equals_brst_on_the_same_grid(alpha_deg, drive, gamma_deg):
    """Run to steady state (slip angle by the belt's lateral speed, longitudinal slip by a torque on
    a wheel whose spin therefore settles, camber by the tilted spin axis), the contact forces equal
    BRST at the measured load, slips and camber within 0.5 % of mu Fz (the issue's bound); the march
    is BRST's node for node, so they agree far closer."""
    speed = 15.0
    g = math.radians(gamma_deg)
    res = _run(BOOK, 0.25, 2.5e-4, speed=speed, fz=4000.0, drive_torque=drive,
               spin_axis=(0.0, math.cos(g), math.sin(g)), tire={"elements": 40},
               belt_vy={"type": "constant", "value": -speed * math.tan(math.radians(alpha_deg))})
    tire = load_brush(BOOK)
    bp = tire.bp.copy()
    bp[brst.NX] = 40
    bp[brst.K_YAW] = bp[brst.K_CAMBER] = 0.0
    last = {k: float(res["tire." + k][-1]) for k in ("Fz", "kappa", "alpha", "gamma", "vx", "Fx", "Fy", "Mz")}
    assert abs(last["gamma"] - g) < 1e-3
    assert abs(res["tire.Fy"][-1] - res["tire.Fy"][-20]) < 1e-3 * last["Fz"]     # settled
    r = brst.evaluate(bp, last["Fz"], kappa=last["kappa"], alpha=last["alpha"], gamma=last["gamma"], vx=last["vx"])
    mu_fz = tire.spec.friction.static * last["Fz"]
    for k in ("Fx", "Fy"):
        assert abs(last[k] - float(r[k])) < 0.005 * mu_fz, (k, last[k], float(r[k]))
        assert abs(last[k] - float(r[k])) < 1e-3 * mu_fz
    assert abs(last["Mz"] - float(r["Mz"])) < 0.005 * mu_fz * float(r["half_length"])
    if drive:
        assert abs(last["Fx"]) > 100.0          # a real longitudinal slip
    if alpha_deg:
        assert abs(last["Fy"]) > 300.0


def test_lateral_step_follows_the_brush_transient(tmp_path):
    """A slip-angle step in adhesion on a rigid ring: elements entering after the step carry the
    new profile, older ones the slip since, so ``e_y = -tan(alpha) min(a - x, s)`` and
    ``F/F_ss = s/a - s^2/(4 a^2)`` for ``s < 2a``, 1 after (s the distance rolled): a relaxation
    length ``F_ss / (dF/ds)(0) = a``. The upwind grid smears the kink, and less with a finer step."""
    f = tmp_path / "theory.yaml"
    f.write_text(THEORY)
    speed, ts = 20.0, 0.01
    alpha = math.radians(0.02)            # theta sigma 0.006: adhesion nearly to the trailing edge
    dev = []
    for step in (1e-4, 2.5e-5):
        res = _run(str(f), ts + 0.02, step, speed=speed, fz=4000.0,
                   belt_vy={"type": "step", "time": ts, "before": 0.0, "after": -speed * math.tan(alpha)})
        t, fy = res.t, res["tire.Fy"]
        a = float(res["tire.half_length"][-1])
        s = (t - ts) * speed
        after = t > ts
        theory = np.where(s < 2 * a, s / a - s * s / (4 * a * a), 1.0)
        dev.append(float(np.max(np.abs(fy[after] / fy[-1] - theory[after]))))
        # relaxation length from the first half of the patch's renewal (the exact law's slope fitted)
        sel = after & (s > 0.05 * a) & (s < 0.5 * a)
        x = s[sel] - s[sel] ** 2 / (4 * a)
        sigma = 1.0 / float(np.sum(x * fy[sel] / fy[-1]) / np.sum(x * x))
        assert sigma == pytest.approx(a, rel=0.02 if step < 1e-4 else 0.06)
        assert fy[-1] == pytest.approx(-2 * 2e7 * a * a * math.tan(alpha), rel=0.01)   # C_alpha = 2 c a^2
    assert dev[1] < 0.01
    assert dev[1] < dev[0]


def test_locked_wheel_slides_at_the_sliding_level_without_chatter(tmp_path):
    """A wheel held by a brake stronger than the road (a falling friction law, 1.1 static, 0.8
    sliding, 3 m/s decay): it stops spinning and stays stopped, every element slides at the belt
    speed, and Fx settles at ``mu(v) Fz``, ``mu(v) = mu_sl + (mu_st - mu_sl) exp(-v/v_d)``, steadily."""
    f = tmp_path / "falling.yaml"
    f.write_text(THEORY.replace("friction: {static: 1.0, sliding: 1.0}",
                                "friction: {static: 1.1, sliding: 0.8, decay_speed: 3 m/s}")
                 .replace("pressure: parabolic", "pressure: parabolic, damping: [2000, 2000]"))
    speed = 10.0
    model, op = rig_model(str(f), speed=speed, fz=4000.0, tire={"elements": 40})
    d = model.model_dump(mode="json")
    d["elements"]["brake"] = {"type": "disc_brake", "i": "hub", "j": "wheel", "position": [0, 0, op["z0"]],
                              "orientation": {"z_axis": [0, 1, 0]}, "value": 3000.0}
    from judder.model.schema import Model
    cm = compile_model(Model.model_validate(d))
    res = simulate(cm, t_end=0.4, step=2.5e-4, output_rate=4000.0, y0=_settle(cm), progress=False)
    tail = res.t > 0.3
    assert np.max(np.abs(res["tire.omega"][tail])) < 1e-6
    assert np.all(res["tire.adhesion"][tail] == 0.0)
    ratio = -res["tire.Fx"][tail] / res["tire.Fz"][tail]
    mu_v = 0.8 + 0.3 * math.exp(-speed / 3.0)
    assert np.std(ratio) < 1e-9                     # no chatter
    # the shear sums the line load over the cells by the midpoint rule (as BRST): sum dx p = Fz (1 + 3e-4)
    u = 1.0 - (np.arange(40) + 0.5) * 2.0 / 40
    midpoint = float(np.sum(2.0 / 40 * 0.75 * (1.0 - u * u)))
    assert np.mean(ratio) == pytest.approx(mu_v * midpoint, rel=1e-6)


@pytest.mark.parametrize("speed_kmh", [10.0, 60.0])
def test_cleat_gives_a_finite_filtered_force(speed_kmh):
    """A 1 x 2 cm cleat under the held hub: forces stay finite, the contact force rises by less
    than the point follower's ``kz h`` (the flanks and the wheel filter it) and returns to the
    rolling value."""
    r = cleat(BOOK, speed=speed_kmh / 3.6, fz=4000.0, height=0.01, length=0.02, step=2.5e-4)
    res = r["result"]
    for k in ("tire.Fz", "tire.Fx", "actuator.force", "slide.fx"):
        assert np.all(np.isfinite(res[k]))
    assert 0.0 < r["contact_fz_rise"] < r["point_follower_rise"]
    assert abs(r["fz_after"] - r["fz_rolling"]) < 0.02 * r["fz_rolling"]
    assert max(abs(v) for v in r["spindle_fx_range"]) < 3.0 * r["fz_rolling"]


def _modes(f, **kw):
    from judder.analysis.linear import modes
    from judder.solve.linearize import linearize
    from judder.solve.statics import equilibrium
    model, op = rig_model(f, speed=0.0, ring=True, tire={"elements": 24, "rows": 2}, **kw)
    cm = compile_model(model)
    st = equilibrium(cm)
    assert st.success
    return modes(linearize(cm, st.y, inputs=[], outputs=[]), f_min=5.0, f_max=300.0), cm, st.y


def test_ring_modes_on_a_fixed_rim_are_the_files_frequencies():
    """The belt of the brush file's ring block on a locked rim, road free (no load): its six modes
    are the ring's own, i.e. the .tir's FREQ_* the block was derived from."""
    from judder.tire.params import load_tir
    P = load_tir(default_tire_path())
    ms, _, _ = _modes(BOOK, fz=0.0, bearing="fixed", road={"height": -0.05})   # the road 5 cm below
    got = sorted((m.direction, m.frequency_hz) for m in ms if m.body == "belt")
    want = sorted([("x", P["FREQ_LONG"]), ("z", P["FREQ_LONG"]), ("y", P["FREQ_LAT"]), ("rx", P["FREQ_YAW"]),
                   ("rz", P["FREQ_YAW"]), ("ry", P["FREQ_WINDUP"])])
    # vertically the rim is held by the rig's hub actuator (1e8 N/m under rim and hub): the belt's z
    # mode is the lower one of belt - sidewall - rim and hub - actuator
    from judder.rigs.tire_dynamic import ACT_K, BRUSH_RIM, HUB_MASS
    kz, mb = load_brush(BOOK).ring["stiffness"]["vertical"], load_brush(BOOK).ring["mass"]
    M = np.diag([mb, BRUSH_RIM[0] + HUB_MASS])
    K = np.array([[kz, -kz], [-kz, kz + ACT_K]])
    fz2 = np.sqrt(np.min(np.linalg.eigvals(np.linalg.solve(M, K)).real)) / (2 * np.pi)
    want = [(d, fz2 if d == "z" else f) for d, f in want]
    assert [g[0] for g in got] == [w[0] for w in want]
    assert np.allclose([g[1] for g in got], [w[1] for w in want], rtol=1e-3)


def test_windup_mode_with_the_rim_free_and_the_patch_sticking():
    """The car's front rim (Iyy 0.40 kg m^2 after the belt's 0.6) on a free axle, standing on the
    brush at 4 kN, the patch sticking: the rim-and-belt rotation mode against the patch lies in the
    20-35 Hz band paper S gives for a free rim (34.7 Hz here), and equals the 3-DOF closed form
    (rim rotation, belt rotation and fore-aft) with the stuck tread's stiffness ``c_px 2a`` at the
    contact, the force at ``Rl`` below the belt centre and the base moved by ``Re`` per radian."""
    ms, cm, y = _modes(BOOK, fz=4000.0)
    rot = [m for m in ms if m.participation.get("wheel", {}).get("ry", 0) > 0.2]
    f = min(m.frequency_hz for m in rot)
    assert 20.0 < f < 35.0
    tire = load_brush(BOOK)
    e = next(e for e in cm.elements if e.name == "tire")
    out = dict(zip(e.output_names, cm.element_outputs(0.0, y)[e.outputs]))
    kc = tire.bp[brst.CPX] * 2.0 * out["half_length"]
    ring = tire.ring
    kx, kw = ring["stiffness"]["longitudinal"], ring["stiffness"]["windup"]
    rl, re = out["Rl"], out["Re"]
    M = np.diag([0.40, ring["inertia"][1], ring["mass"]])
    K = np.array([[kw, -kw, 0], [-kw, kw + kc * rl * re, -kc * rl], [0, -kc * re, kx + kc]])
    f3 = np.sort(np.sqrt(np.linalg.eigvals(np.linalg.solve(M, K)).real)) / (2 * np.pi)
    assert f == pytest.approx(f3[0], rel=0.02)


def test_relaxation_length_with_the_ring_is_cornering_over_lateral_stiffness():
    """With the ring's compliance in series with the tread the response is carcass-dominated and
    near first order: the distance to 63 % of a slip step equals ``C_alpha / C_Fy``, the cornering
    stiffness over the tyre's static lateral stiffness (tread and ring in series; Pacejka ch. 7),
    both measured on the same rig: C_Fy at standstill at 1 mHz, C_alpha from the step's end."""
    from judder.analysis.linear import frf
    from judder.rigs.tire_dynamic import slip_step
    from judder.solve.linearize import linearize
    from judder.solve.statics import equilibrium
    model, _ = rig_model(BOOK, speed=0.0, fz=4000.0, ring=True, bearing="fixed")
    cm = compile_model(model)
    lin = linearize(cm, equilibrium(cm).y, inputs=["belt_vy"], outputs=["tire.Fy"])
    c_fy = abs(frf(lin, np.array([1e-3]))[0, 0, 0] * 2j * np.pi * 1e-3)
    alpha, speed = math.radians(0.2), 20.0
    r = slip_step(BOOK, speed=speed, fz=4000.0, alpha=alpha, ring=True)
    c_alpha = abs(r["fy_after"]) / alpha
    assert r["tau_63"] * speed == pytest.approx(c_alpha / c_fy, rel=0.05)
    # the ring softens the tyre laterally far below the tread's own 2 c_py a
    a = float(r["result"]["tire.half_length"][-1])
    assert c_fy < 0.5 * load_brush(BOOK).bp[brst.CPY] * 2 * a


def test_per_element_view_of_the_run_is_brsts_profile_at_steady_state():
    """``node_outputs``: each node's deflection, stress and stick/slide at the end of a steady run
    equal BRST's profile on the same grid at the measured operating point."""
    from judder.rigs.tire_dynamic import tread_profile
    speed = 15.0
    res = _run(BOOK, 0.2, 2.5e-4, speed=speed, fz=4000.0, drive_torque=-300.0,
               tire={"elements": 30, "node_outputs": True},
               belt_vy={"type": "constant", "value": -speed * math.tan(math.radians(3.0))})
    got = tread_profile(res)
    bp = load_brush(BOOK).bp.copy()
    bp[brst.NX] = 30
    bp[brst.K_YAW] = bp[brst.K_CAMBER] = 0.0
    last = {k: float(res["tire." + k][-1]) for k in ("Fz", "kappa", "alpha", "gamma", "vx")}
    want = brst.profile(bp, last["Fz"], kappa=last["kappa"], alpha=last["alpha"], gamma=last["gamma"], vx=last["vx"])
    assert got["e_y"].shape == (3, 30)
    for q in ("x", "y", "p"):
        assert np.allclose(got[q], want[q], rtol=1e-9, atol=1e-12)
    # the spin is still settling under the brake torque (1e-5 of the slip): a run of 0.2 s
    for q in ("e_x", "e_y", "tau_x", "tau_y"):
        assert np.allclose(got[q], want[q], atol=1e-4 * np.max(np.abs(want[q])))
    assert np.sum(got["sliding"] != want["sliding"]) <= 1
    assert 0 < np.sum(got["sliding"]) < got["sliding"].size       # both stick and slide along the patch


def test_bad_input_is_a_one_line_error_naming_the_field(tmp_path, monkeypatch, capsys):
    from cli_run import run_main

    from judder.errors import ModelError
    from judder.model.schema import Model
    body = {"w": {"mass": 10.0, "inertia": [0.3, 0.5, 0.3], "com": [0, 0, 0.29]}}

    def model(**tire):
        spec = {"type": "tire_brush", "wheel": "w", "center": [0, 0, 0.29], **tire}
        return compile_model(Model.model_validate({"bodies": body, "elements": {"t": spec}}))
    with pytest.raises(ModelError, match="not found") as e:
        model(file=str(tmp_path / "none.brush.yaml"))
    assert e.value.field == "elements.t.file"
    with pytest.raises(ModelError, match="tire fit") as e:
        model(tir=str(tmp_path / "x.tir"))
    assert e.value.field == "elements.t.tir"
    f = tmp_path / "rigid.yaml"
    f.write_text(THEORY)
    with pytest.raises(ModelError, match="rigid ring") as e:
        model(file=str(f), ring_residual=True)
    assert e.value.field == "elements.t.ring_residual"
    for bad in ({"file": str(f), "tir": "x.tir"}, {"file": str(f), "elements": 1}, {"file": str(f), "rows": 20}):
        with pytest.raises(Exception) as e:
            model(**bad)
        assert "elements.t" in str(e.value) or "t." in str(e.value)
    # the command line: one line, status 2, and nothing written
    png = tmp_path / "p.png"
    code, out, err = run_main(monkeypatch, capsys, "tire", "rig", str(f), "--ring", "--profile", png)
    assert code == 2 and "ring" in (out + err) and len((out + err).strip().splitlines()) <= 2 and not png.exists()
    code, out, err = run_main(monkeypatch, capsys, "tire", "rig", str(default_tire_path()), "--profile", png)
    assert code == 2 and "--profile" in (out + err) and not png.exists()
    code, out, err = run_main(monkeypatch, capsys, "bench", "tire", "--model", "swift")
    assert code == 2 and "--model" in (out + err)
    code, out, err = run_main(monkeypatch, capsys, "tire", "rig", str(f), "--test", "slip-step", "--profile", png)
    assert code == 0 and png.stat().st_size > 10000


def test_friction_map_is_read_under_every_element(tmp_path):
    """A locked wheel slides over a step from mu 1 to 0.5 on the belt (constant friction law): the
    shear follows the share of the patch's load past the step, ``Fx/Fz = sum_k w_k mu(x_k + v t)``
    (w_k the midpoint weights of the parabolic pressure), a ramp over the patch length, where a
    friction taken at the contact point would jump."""
    f = tmp_path / "flat.yaml"
    f.write_text(THEORY.replace("pressure: parabolic", "pressure: parabolic, damping: [2000, 2000]"))
    speed, x_step, n = 10.0, 1.3, 40
    fmap = {"x": [-100.0, x_step, x_step + 1e-4, 100.0], "mu": [1.0, 1.0, 0.5, 0.5]}
    model, op = rig_model(str(f), speed=speed, fz=4000.0, tire={"elements": n}, road={"friction": fmap})
    d = model.model_dump(mode="json")
    d["elements"]["brake"] = {"type": "disc_brake", "i": "hub", "j": "wheel", "position": [0, 0, op["z0"]],
                              "orientation": {"z_axis": [0, 1, 0]}, "value": 3000.0}
    from judder.model.schema import Model
    cm = compile_model(Model.model_validate(d))
    res = simulate(cm, t_end=0.16, step=1e-4, output_rate=10000.0, y0=_settle(cm), progress=False)   # locks by 0.08 s
    a = float(res["tire.half_length"][-1])
    u = 1.0 - (np.arange(n) + 0.5) * 2.0 / n
    w = 2.0 / n * 0.75 * (1.0 - u * u)
    # held: the brake's stick spring gives as the torque falls (0.4 rad/s, 1 % of the belt speed)
    locked = np.abs(res["tire.omega"]) < 1.0
    assert locked[res.t > 0.09].all()
    sel = res.t > 0.09
    t, ratio = res.t[sel], -res["tire.Fx"][sel] / res["tire.Fz"][sel]
    x_road = u[None, :] * a + speed * t[:, None]        # the belt's coordinate under each element
    want = np.sum(w * np.interp(x_road, fmap["x"], fmap["mu"]), axis=1)
    assert np.max(np.abs(ratio - want)) < 1e-3
    ramp = (t > (x_step - a) / speed + 2e-3) & (t < (x_step + a) / speed - 2e-3)
    assert ramp.sum() > 90 and np.all((ratio[ramp] < 0.99 * w.sum()) & (ratio[ramp] > 0.51 * w.sum()))


@pytest.mark.parametrize("args, field", [(["--speed", "-5"], "--speed"), (["--speed", "1e9"], "--speed"),
                                         (["--fz", "-1"], "--fz")])
def test_rig_refuses_absurd_speed_and_load(monkeypatch, capsys, args, field):
    from cli_run import run_main
    code, out, err = run_main(monkeypatch, capsys, "tire", "rig", BOOK, "--test", "slip-step", *args)
    assert code == 2 and field in (out + err) and "t_end" not in (out + err)
