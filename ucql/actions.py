"""The robot's ten actions (the paper's Table I) and the decoder that turns one into a RobotCommand.

An action "calls" the passerby when the robot speaks to them; that is the paper's "positive"
in its confusion matrix. Durations are nominal: a0 waits up to 5 s ("until somebody comes": the
runtime ends it early when the passerby state changes), speech lasts as long as its utterance.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass

from ucql.devices import RobotCommand

__all__ = ["ACTION_SPECS", "CALL_ACTIONS", "N_ACTIONS", "Action", "ActionDecoder", "ActionSpec"]


class Action(enum.IntEnum):
    WAIT = 0
    GREET = 1
    LOOK_AT = 2
    JOY_MOTION = 3
    BLINK = 4
    SAY_SORRY = 5
    SAY_EXCUSE_ME = 6
    SAY_RAINY = 7
    EXPLAIN_SERVICE = 8
    SAY_GOODBYE = 9

    @property
    def symbol(self) -> str:
        return f"a{int(self)}"

    @property
    def spec(self) -> ActionSpec:
        return ACTION_SPECS[self]


@dataclass(frozen=True)
class ActionSpec:
    description: str
    is_call: bool
    duration: float  # seconds the robot is busy with it
    utterance: str | None = None  # Japanese, romanised, as the Sota would say it


ACTION_SPECS: dict[Action, ActionSpec] = {
    Action.WAIT: ActionSpec("Robot waits for 5 secs until somebody comes.", False, 5.0),
    Action.GREET: ActionSpec("Robot calls a passerby with a greeting.", True, 1.6, "Konnichiwa!"),
    Action.LOOK_AT: ActionSpec("Robot looks at a passerby.", False, 1.0),
    Action.JOY_MOTION: ActionSpec("Robot represents joy by the robot's motion.", False, 2.0),
    Action.BLINK: ActionSpec("Robot blinks the robot's eyes.", False, 0.8),
    Action.SAY_SORRY: ActionSpec(
        'Robot says "I\'m sorry." in Japanese.', True, 1.2, "Gomen nasai."
    ),
    Action.SAY_EXCUSE_ME: ActionSpec(
        'Robot says "Excuse me." in Japanese.', True, 1.2, "Sumimasen."
    ),
    Action.SAY_RAINY: ActionSpec(
        'Robot says "It\'s rainy today." in Japanese.', True, 1.8, "Kyou wa ame desu ne."
    ),
    Action.EXPLAIN_SERVICE: ActionSpec(
        "Robot says how to start their own service.",
        True,
        5.0,
        "Taburetto no gamen ni sawaru to, douga ga hajimarimasu yo.",
    ),
    Action.SAY_GOODBYE: ActionSpec("Robot says goodbye.", True, 1.2, "Sayounara!"),
}

N_ACTIONS = len(Action)
CALL_ACTIONS = frozenset(a for a, s in ACTION_SPECS.items() if s.is_call)

# Poses in radians by Sota joint name. Arms down is the SDK's {0, -900, 0, 900, 0, 0, 0, 0}.
_ARMS_DOWN = {
    "l_shoulder_joint": -1.5708,
    "l_elbow_joint": 0.0,
    "r_shoulder_joint": 1.5708,
    "r_elbow_joint": 0.0,
}
_ARMS_UP = {
    "l_shoulder_joint": 0.6,
    "l_elbow_joint": -0.8,
    "r_shoulder_joint": -0.6,
    "r_elbow_joint": 0.8,
}
_WAVE = {"r_shoulder_joint": -0.3, "r_elbow_joint": 1.2}
_EYES_ON = (40, 120, 255)
_EYES_HAPPY = (255, 180, 40)
_EYES_OFF = (0, 0, 0)


class ActionDecoder:
    """Action -> RobotCommand (the paper's Action Decoder). ``target`` is the addressed person's
    head in the robot frame (metres), so looking and speaking face them."""

    def decode(
        self, action: Action, target: tuple[float, float, float] | None = None
    ) -> RobotCommand:
        spec = ACTION_SPECS[Action(action)]
        look = tuple(float(v) for v in target) if target is not None else None
        speech = (
            dict(utterance=spec.utterance, utterance_duration=spec.duration)
            if spec.utterance
            else {}
        )
        label = Action(action).symbol
        match Action(action):
            case Action.WAIT:
                return RobotCommand(
                    _ARMS_DOWN, duration=spec.duration, eye_color=_EYES_ON, label=label
                )
            case Action.GREET | Action.SAY_GOODBYE:
                return RobotCommand(
                    {**_ARMS_DOWN, **_WAVE},
                    duration=0.8,
                    look_at=look,
                    eye_color=_EYES_ON,
                    label=label,
                    **speech,
                )
            case Action.LOOK_AT:
                return RobotCommand(
                    {}, duration=spec.duration, look_at=look, eye_color=_EYES_ON, label=label
                )
            case Action.JOY_MOTION:
                return RobotCommand(
                    {**_ARMS_UP, "body_yaw_joint": 0.0},
                    duration=spec.duration,
                    eye_color=_EYES_HAPPY,
                    label=label,
                )
            case Action.BLINK:
                return RobotCommand({}, duration=spec.duration, eye_color=_EYES_OFF, label=label)
            case _:
                return RobotCommand(
                    _ARMS_DOWN,
                    duration=0.6,
                    look_at=look,
                    eye_color=_EYES_ON,
                    label=label,
                    **speech,
                )
