"""Brake force distribution: one deceleration command split into the four wheels' brake torques.

Kept apart from the ``disc_brake`` family module so it imports without the element registry.
"""

from __future__ import annotations

import numpy as np


def brake_system(deceleration, mass: float, wheel_radius: float, front_share: float = 0.8) -> dict:
    """Mean brake torques of the four wheels (N*m) for a vehicle deceleration (m/s^2, scalar or array):
    total ``m a r`` split ``front_share`` to the front axle (paper J: 80 %), half to each side.
    Keys fl, fr, rl, rr; feed them to the brakes' inputs (e.g. as table signals)."""
    total = mass * np.asarray(deceleration, float) * wheel_radius
    front, rear = 0.5 * front_share * total, 0.5 * (1.0 - front_share) * total
    return {"fl": front, "fr": front, "rl": rear, "rr": rear}
