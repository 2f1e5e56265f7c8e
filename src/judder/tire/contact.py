"""The contact geometry a point-contact tyre shares (Magic Formula ``tire``, brush ``tire_brush``;
the forces go on with ``judder.elements._geom.apply_contact``).

From the wheel centre ``C`` and the spin axis ``a`` (pointing left): the local road plane at the point
below C, then again at the contact point the first pass finds (two passes); heading
``x_c = a x n``, wheel-plane "down" ``d = a x x_c``, ``cos(g) = -d . n`` and the loaded radius ``rl``
(distance from C along d to the plane). Returns ``ok = False`` for a wheel lying flat.
"""

from __future__ import annotations

import math

from judder.jit import njit
from judder.tire.road import road_eval


@njit(inline="always")
def cross(a0, a1, a2, b0, b1, b2):
    return a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0


@njit(inline="always")
def road_plane(tab, orr, C, a0, a1, a2, t, dh):
    """``(ok, px, py, rl, cosg, mu, n0, n1, n2, x0, x1, x2, d0, d1, d2)``: contact point (x, y), loaded
    radius, cos of the wheel plane against the normal, road friction, normal, heading, down."""
    px, py = C[0], C[1]
    ok = True
    rl = cosg = mu = 0.0
    n0 = n1 = n2 = x0 = x1 = x2 = d0 = d1 = d2 = 0.0
    for _ in range(2):
        h, hx, hy, mu = road_eval(tab, orr, px, py, t, dh)
        nn = math.sqrt(hx * hx + hy * hy + 1.0)
        n0, n1, n2 = -hx / nn, -hy / nn, 1.0 / nn
        x0, x1, x2 = cross(a0, a1, a2, n0, n1, n2)
        nx = math.sqrt(x0 * x0 + x1 * x1 + x2 * x2)
        if nx < 1e-9:
            ok = False
            break
        x0, x1, x2 = x0 / nx, x1 / nx, x2 / nx
        d0, d1, d2 = cross(a0, a1, a2, x0, x1, x2)
        cosg = -(d0 * n0 + d1 * n1 + d2 * n2)
        if cosg < 1e-6:
            ok = False
            break
        rl = ((C[0] - px) * n0 + (C[1] - py) * n1 + (C[2] - h) * n2) / cosg
        px, py = C[0] + rl * d0, C[1] + rl * d1
    return ok, px, py, rl, cosg, mu, n0, n1, n2, x0, x1, x2, d0, d1, d2


@njit(inline="always")
def road_velocity(tab, orr, ip, e, col, u):
    """The road surface's velocity (x, y, z) at the contact: the road's own (tab) plus the inputs in
    ip columns ``col+1 .. col+3`` (belt x, y velocities and the height input's rate), -1 for none."""
    vb0, vb1, vb2 = tab[orr + 7], tab[orr + 8], tab[orr + 9]
    k = ip[e, col + 1]
    if k >= 0:
        vb0 += u[k]
    k = ip[e, col + 2]
    if k >= 0:
        vb1 += u[k]
    k = ip[e, col + 3]
    if k >= 0:
        vb2 += u[k]
    return vb0, vb1, vb2

