"""Head (and body) angles that turn a Sota's face toward a point, without a physics engine.

The real Sota's SDK takes joint angles only, so ``RobotCommand.look_at`` is solved on the robot
computer's side: the head yaws first and the body yaws only by what the head's range lacks (as
the simulated controller does), pitch is clipped to the practical +-0.5 rad, roll is levelled.
Geometry from REFERENCE.md section 2: the head's yaw/pitch/roll joints sit 0.195 m above the
base (body yaw at 0.005 m plus 0.190 m); the small offset of the eyes from the neck is ignored
(under 1 degree at a passerby's distance).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

__all__ = ["HEAD_HEIGHT", "gaze_targets"]

HEAD_HEIGHT = 0.195  # m above the base, robot frame
_BODY_LIMIT = 1.077
_HEAD_YAW_LIMIT = 1.496
_HEAD_PITCH_LIMIT = 0.5
_MARGIN = 0.05  # rad kept between the head yaw and its limit before the body turns


def gaze_targets(point: Sequence[float], body_yaw: float = 0.0) -> dict[str, float]:
    """Robot-frame point (x forward, y left, z up; metres) -> joint radians by Sota joint name.

    ``body_yaw`` is where the body is meant to be; it moves only when the head cannot reach.
    Positive head pitch looks down (the simulated model's convention).
    """
    x, y, z = (float(v) for v in point)
    if not all(math.isfinite(v) for v in (x, y, z)):
        raise ValueError(f"look_at point must be finite, got {tuple(point)}")
    psi = math.atan2(y, x)
    body = min(max(float(body_yaw), -_BODY_LIMIT), _BODY_LIMIT)
    head = psi - body
    reach = _HEAD_YAW_LIMIT - _MARGIN
    if abs(head) > reach:
        head = math.copysign(reach, head)
        body = min(max(psi - head, -_BODY_LIMIT), _BODY_LIMIT)
        head = min(max(psi - body, -_HEAD_YAW_LIMIT), _HEAD_YAW_LIMIT)
    pitch = math.atan2(-(z - HEAD_HEIGHT), math.hypot(x, y))
    pitch = min(max(pitch, -_HEAD_PITCH_LIMIT), _HEAD_PITCH_LIMIT)
    return {
        "body_yaw_joint": body,
        "head_yaw_joint": head,
        "head_pitch_joint": pitch,
        "head_roll_joint": 0.0,
    }
