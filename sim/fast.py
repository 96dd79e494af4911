"""The fast path: the lobby's people, a logical robot and the paper's runtime, no rendering.

Why it is fast and still honest: people and their reactions are the same :class:`Lobby` as in
the rendered world; only the robot's body and the camera are replaced. :class:`LogicalRobot` is
busy for each command's duration and reports what it shows (utterance, motion, LEDs) exactly as
the MuJoCo robot would; :class:`GroundTruthPerception` gives the runtime the ground-truth phase
of the person it addresses (chosen by the estimator's priority rule); the
:class:`ucql.runtime.Runtime` and the agent are the very objects the rendered and real systems
use. Most lobby time is empty: :meth:`FastSimulation.run` then jumps to the earlier of the next
arrival and the end of the running action, so the agent still decides in s_00 at every action's
end (every 5 s while waiting) as the real robot does, and nothing happens in between.

Another perception (the fitted noise model of the estimator work) plugs in through
``perception_factory``. Same seed, same scenario, same policy: the same episode log, bit for
bit.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from sim.episodes import EpisodeRecorder
from sim.layout import robot_from_world
from sim.lobby import IDLE, Lobby, PasserbyView, RobotOutput, act_from_command
from sim.scenario import Scenario
from sim.seeding import streams
from ucql.actions import Action, ActionDecoder
from ucql.agent import UCQLAgent
from ucql.devices import RobotCommand, RobotStatus
from ucql.estimator import EstimatorConfig
from ucql.reward import RewardFunction
from ucql.runtime import Percept, Perception, Recorder, Runtime
from ucql.states import PasserbyState

__all__ = ["FastSimulation", "GroundTruthPerception", "LogicalRobot", "SimulationResult"]

S = PasserbyState

#: The estimator's engagement priority for whom to address (ucql/estimator.py), most first.
PRIORITY = {
    S.ESTABLISHED: 6,
    S.APPROACHING: 5,
    S.HESITATING: 4,
    S.LOOK_AT: 3,
    S.PASSING_BY: 2,
    S.LEAVING: 1,
    S.NOT_FOUND: 0,
}

_NOBODY = Percept(S.NOT_FOUND, None, None, "nobody in view")


#: The estimator as the simulated lobby's robot runs it: Leaving only after engagement, which is
#: what the behaviour model's ground truth means by it (a crosser who never looked is Passing By
#: until out of view).
_LOBBY_ESTIMATOR = EstimatorConfig(leave_requires_engagement=True)


class LogicalRobot:
    """A robot without a body (``ucql.devices.Robot``): busy for each command's duration, and
    what it shows people, as the MuJoCo robot would show it. The caller sets ``now``."""

    def __init__(self, scenario: Scenario) -> None:
        self.now = 0.0
        self.world_from_robot = np.linalg.inv(robot_from_world(scenario.layout))
        self._pose = dict(ActionDecoder().decode(Action.WAIT).joint_targets)  # arms down
        self._eye: tuple[int, int, int] | None = None
        self._busy_until = 0.0
        self._motion_until = 0.0
        self._speech_until = 0.0
        self._pending: tuple | None = None
        self.commands = 0
        self._status_busy = RobotStatus(busy=True, joint_positions={})
        self._status_free = RobotStatus(busy=False, joint_positions={})

    def execute(self, command: RobotCommand) -> bool:
        now = self.now
        pose = self._pose
        motion = command.look_at is not None or any(
            abs(v - pose.get(k, math.inf)) > 0.05 for k, v in command.joint_targets.items()
        )
        # What people perceive is worked out only if someone is there to perceive it
        # (output()); in an empty lobby the command is dropped unseen (discard()).
        self._pending = (command, now, dict(pose), self._eye)
        pose.update(command.joint_targets)
        if command.eye_color is not None:
            self._eye = command.eye_color
        self._busy_until = now + command.total_duration
        self._motion_until = now + command.duration if motion else now
        self._speech_until = now + command.utterance_duration if command.utterance else now
        self.commands += 1
        return True

    def status(self) -> RobotStatus:
        return self._status_busy if self.now < self._busy_until - 1e-9 else self._status_free

    def stop(self) -> None:
        self._busy_until = self._motion_until = self._speech_until = self.now

    def discard(self) -> None:
        """Forget the command just started: nobody was there to see it."""
        self._pending = None

    def output(self) -> RobotOutput:
        """What people can perceive during the coming tick (the act started is reported once)."""
        pending, self._pending = self._pending, None
        started = None
        if pending is not None:
            command, t, pose, eye = pending
            started = act_from_command(
                command, t, world_from_robot=self.world_from_robot, pose_before=pose, eye_before=eye
            )
        moving = self.now < self._motion_until
        speaking = self.now < self._speech_until
        if started is None and not moving and not speaking:
            return IDLE
        return RobotOutput(started, moving, speaking)


class GroundTruthPerception:
    """Perception for the fast path: the ground-truth phase of the person the robot addresses.

    Whom to address follows the estimator's rule (ucql/estimator.py, choose_target): the most
    engaged person, nearest first; the current target keeps the floor unless someone out-ranks
    them for ``switch_margin`` seconds.
    """

    def __init__(self, lobby: Lobby, scenario: Scenario, switch_margin: float | None = None):
        self.lobby = lobby
        self.robot_from_world = robot_from_world(scenario.layout)
        self.switch_margin = (
            EstimatorConfig().switch_margin if switch_margin is None else float(switch_margin)
        )
        self._target: int | None = None
        self._challenger: tuple[int, float] | None = None

    def perceive(self, t: float) -> Percept:
        views = [v for v in self.lobby.views if v.phase != S.NOT_FOUND]
        if not views:
            self._target, self._challenger = None, None
            return _NOBODY
        best = max(views, key=_rank)
        current = next((v for v in views if v.id == self._target), None)
        chosen = current
        reason = "keeping the current target"
        if current is None:
            chosen, self._challenger = best, None
            reason = "the most engaged person in view"
        elif best.id != current.id and PRIORITY[best.phase] > PRIORITY[current.phase]:
            if self._challenger is None or self._challenger[0] != best.id:
                self._challenger = (best.id, t)
            if t - self._challenger[1] >= self.switch_margin - 1e-9:
                chosen, self._challenger = best, None
                reason = "switched: a more engaged person"
        else:
            self._challenger = None
        assert chosen is not None
        self._target = chosen.id
        return Percept(chosen.phase, chosen.id, self._head_robot(chosen), reason)

    def _head_robot(self, v: PasserbyView) -> tuple[float, float, float]:
        m = self.robot_from_world
        x, y, z = v.head
        return (
            float(m[0, 0] * x + m[0, 1] * y + m[0, 2] * z + m[0, 3]),
            float(m[1, 0] * x + m[1, 1] * y + m[1, 2] * z + m[1, 3]),
            float(m[2, 0] * x + m[2, 1] * y + m[2, 2] * z + m[2, 3]),
        )


def _rank(v: PasserbyView) -> tuple[int, float]:
    return PRIORITY[v.phase], -v.robot_distance


PerceptionFactory = Callable[[Lobby, Scenario, np.random.Generator], Perception]


@dataclass(frozen=True)
class SimulationResult:
    """A finished (or paused) fast run: the episode log and its summary."""

    summary: dict[str, Any]
    recorder: EpisodeRecorder
    wall_s: float

    @property
    def episodes(self) -> list:
        return self.recorder.episodes


class FastSimulation:
    """Lobby + logical robot + ground-truth perception + the paper's runtime, on one clock.

    ``agent`` defaults to Q_B with softmax at T = 1 and learning off; pass any UCQLAgent
    (learning on for the experiment). ``run(hours)`` can be called repeatedly and continues.
    """

    def __init__(
        self,
        scenario: Scenario,
        seed: int = 0,
        agent: UCQLAgent | None = None,
        *,
        perception_factory: PerceptionFactory | None = None,
        recorder: Recorder | None = None,
        reward: RewardFunction | None = None,
        perception: str = "noisy",
    ) -> None:
        """``perception``: "noisy" (default: the scenario's fitted perception-noise model in
        front of the estimator, so the fast path does not pretend perception is perfect) or
        "truth" (the addressed person's ground-truth phase). A ``perception_factory`` wins."""
        from sim.policies import make_agent

        self.scenario = scenario
        self.seed = int(seed)
        st = streams(seed)
        self.lobby = Lobby(scenario, st.behaviour, crowd_rng=st.crowd)
        self.robot = LogicalRobot(scenario)
        self.agent = agent if agent is not None else make_agent("q_b", scenario, st.agent).agent
        if perception_factory is None and perception == "noisy":
            from sim.perception_model import noisy_perception_factory

            perception_factory = noisy_perception_factory(estimator_config=_LOBBY_ESTIMATOR)
        elif perception_factory is None and perception != "truth":
            raise ValueError(f"perception: must be 'noisy' or 'truth', got {perception!r}")
        self.perception = (
            perception_factory(self.lobby, scenario, st.perception)
            if perception_factory is not None
            else GroundTruthPerception(self.lobby, scenario)
        )
        self.runtime = Runtime(
            self.perception,
            self.agent,
            self.robot,
            reward if reward is not None else RewardFunction(scenario.reward),
            recorder=recorder,
        )
        self.episodes = EpisodeRecorder.for_scenario(scenario)
        self.dt = scenario.crowd.dt
        self.t = 0.0
        self.wall_s = 0.0
        self.jumps = 0
        self.steps = 0

    def run(self, hours: float, progress: Callable[[float], None] | None = None) -> None:
        """Simulate ``hours`` more lobby hours; ``progress(t)`` is called every simulated minute.

        The same calls give the same run. Splitting a run into several calls can change it: the
        last crowd step of a call is cut short at its end, and after an empty-lobby jump the
        steps are off the ``dt`` grid, so a split there integrates differently from one long
        call (measured: 60 one-minute calls vs one 1-hour call on paper_lobby differ; two
        half-hour calls happened not to). The experiment runs each session in one call."""
        if not math.isfinite(hours) or hours < 0:
            raise ValueError(f"hours: must be a non-negative number, got {hours}")
        started = time.perf_counter()
        lobby, robot, runtime, episodes = self.lobby, self.robot, self.runtime, self.episodes
        dt = self.dt
        t_end = self.t + hours * 3600.0
        next_report = self.t + 60.0
        if self.steps == 0 and self.jumps == 0:
            runtime.tick(self.t)  # the robot starts its first action at once
        while self.t < t_end - 1e-9:
            t = self.t
            if lobby.is_empty:
                end = runtime.action_end_time
                target = min(lobby.next_event_time() - dt, t_end, math.inf if end is None else end)
                if target > t + 1e-9:
                    lobby.skip_to(target)
                    robot.discard()  # nobody there to see what the robot started
                    self.t = target
                    robot.now = target
                    runtime.tick(target)
                    episodes.update(target, (), lobby.pop_events())
                    self.jumps += 1
                    if progress is not None and target >= next_report:
                        progress(target)
                        next_report = target + 60.0
                    continue
            robot.now = t
            lobby.step(min(dt, t_end - t), robot.output())
            self.t = t = lobby.time
            robot.now = t
            runtime.tick(t)
            episodes.update(t, lobby.views, lobby.pop_events())
            self.steps += 1
            if progress is not None and t >= next_report:
                progress(t)
                next_report = t + 60.0
        self.wall_s += time.perf_counter() - started

    def result(self) -> SimulationResult:
        """Close the open episodes and summarise everything so far (call once, at the end)."""
        self.episodes.close_all()
        summary = self.episodes.summary(self.t / 3600.0)
        return SimulationResult(summary, self.episodes, self.wall_s)
