"""The contract every registered element family keeps, checked family by family on its sample
element (``judder.bench.element_sample``: the module's BENCH_SPEC or the bench table): it packs
with named states and outputs with units, the compiled Jacobian (grouped finite differences over the
declared sparsity pattern) equals a dense central-difference Jacobian of the right-hand side, the
conservative families have a symmetric stiffness at their unloaded pose, and a family that
declares a vehicle role offers what ``judder.vehicle.view`` relies on."""

import numpy as np
import pytest

from judder.bench import element_partners, element_sample
from judder.elements.registry import families
from judder.mbs.compile import compile_model
from judder.model.schema import Model

FAMILIES = sorted(families())
MOVING = {"a": {"mass": 2.0, "inertia": [0.1, 0.1, 0.1], "com": [0, 0, 0.0], "velocity": [1.0, 0, 0]},
          "b": {"mass": 1.0, "inertia": [0.05, 0.06, 0.07], "com": [0, 0, 0.0], "velocity": [1.0, 0.01, 0],
                "angular_velocity": [0.1, 3.0, 0.2]}}
# elastic without dissipation: their generalised stiffness at the unloaded pose is symmetric
CONSERVATIVE = {"bushing": {"damping": [0, 0, 0], "rot_damping": [0, 0, 0]},
                "spring_damper": {"damping": 0.0}, "coil_spring": {"preload": None, "bump_gap": 0.05}}


def _model(name, bodies=MOVING, **change):
    spec = dict(element_sample(name), **change)
    return Model.model_validate({"bodies": bodies, "elements": {"e": spec, **element_partners(name)},
                                 "gravity": [0, 0, 0]})


def _state(cm):
    y = cm.y0.copy()
    # a small deflection in every direction, so every branch computes something and no law sits
    # at a kink (a bearing's axial play, a gear's backlash, a stop)
    y[13:16] += (7e-4, 6e-4, 1e-3)
    return y


@pytest.mark.parametrize("name", FAMILIES)
def test_every_family_has_a_sample(name):
    assert element_sample(name) is not None, f"family {name} needs a BENCH_SPEC (its sample element)"


@pytest.mark.parametrize("name", FAMILIES)
def test_packing_names_states_and_outputs(name):
    from judder.units import registry
    cm = compile_model(_model(name))
    e = next(e for e in cm.elements if e.name == "e")
    internal = [s for s in cm.state_names[13 * cm.nb:] if s.startswith("e.")]
    assert len(internal) == e.states.stop - e.states.start
    assert len(cm.state_units) == cm.n
    assert len(e.output_names) == e.outputs.stop - e.outputs.start and len(set(e.output_names)) == len(e.output_names)
    units = [cm.channel_units[i] for i, c in enumerate(cm.channel_names) if c.startswith("e.")] or []
    for u in units:
        if u:
            registry().Unit(u)          # every unit is one pint reads
    assert np.all(np.isfinite(cm.f(0.0, _state(cm))))


@pytest.mark.parametrize("name", FAMILIES)
def test_jacobian_equals_dense_differences(name):
    cm = compile_model(_model(name))
    y = _state(cm)
    J = cm.jacobian(0.0, y)
    Jd = np.empty_like(J)
    for k in range(cm.n):
        h = 1e-6 * max(1.0, abs(y[k]))
        yp, ym = y.copy(), y.copy()
        yp[k] += h
        ym[k] -= h
        Jd[:, k] = (cm.f(0.0, yp) - cm.f(0.0, ym)) / (2 * h)
    scale = np.maximum(np.abs(Jd).max(axis=0), 1e-9)
    # the declared pattern covers every entry the dense differences find
    outside = (np.abs(Jd) > 1e-6 * scale) & ~cm.pattern
    assert not outside.any(), [(cm.state_names[i], cm.state_names[j]) for i, j in zip(*np.nonzero(outside))][:5]
    # the compiled Jacobian is a forward difference: 0.3 % off on the gear's p^1.5 contact law
    # (measured), 1e-6 or less elsewhere; a missed or misplaced entry is off by order 1
    err = np.abs(J - Jd).max(axis=0) / scale
    assert err.max() < 1e-2, (cm.state_names[int(np.argmax(err))], float(err.max()))


@pytest.mark.parametrize("name", sorted(CONSERVATIVE))
def test_conservative_stiffness_is_symmetric(name):
    from judder.solve.linearize import linearize
    rest = {k: {kk: vv for kk, vv in b.items() if kk not in ("velocity", "angular_velocity")}
            for k, b in MOVING.items()}
    cm = compile_model(_model(name, rest, **CONSERVATIVE[name]))
    lin = linearize(cm, cm.y0, inputs=[], outputs=[])
    n6 = 6 * cm.nb
    mass = np.concatenate([np.r_[[m] * 3, np.diag(Ib)] for m, Ib in zip(lin.masses, lin.inertias)])
    K = -mass[:, None] * lin.A[n6:2 * n6, :n6]      # generalised force per generalised displacement
    assert np.abs(K).max() > 0
    assert np.abs(K - K.T).max() < 1e-6 * np.abs(K).max()


@pytest.mark.parametrize("name", [n for n in FAMILIES if families()[n].role])
def test_declared_roles_offer_what_the_vehicle_view_reads(name):
    fam = families()[name]
    m = _model(name)
    spec = m.elements["e"]
    cm = compile_model(m)
    e = next(e for e in cm.elements if e.name == "e")
    if fam.role == "tyre":
        assert spec.wheel in m.bodies and len(spec.spin_axis) == 3 and len(spec.forward) == 3
        assert {"Fz", "Re"} <= set(e.output_names)
    elif fam.role == "brake":
        assert spec.i in m.bodies and spec.j in m.bodies
        assert {"input", "scale", "value", "btv"} <= set(type(spec).model_fields)
        assert {"theta", "torque", "capacity", "spin_rate"} <= set(e.output_names)
    else:
        pytest.fail(f"unknown role {fam.role!r}: add what it must offer here and to judder.vehicle.view")
