"""The paper's system loop (Algorithm 6 with Algorithms 1 and 2), one class for every backend.

Each tick: perceive -> passerby state of the addressed person -> double-Markov state
s_t = 7 * prev + cur (prev = the state at the previous tick) -> if the running action has
finished, update Q with r(s_ta, a_ta, s_tc) -> if the robot is idle, select an action and
decode it into a RobotCommand for the robot. The runtime never knows whether the perception and
robot behind its protocols are simulated or real; the caller owns the clock and calls ``tick(t)``.

a0 ("wait 5 s until somebody comes") ends early when the passerby state changes, so the agent
chooses at the moment a passerby appears (s_0j), becomes Established (s_i5) or leaves (s_56),
which is where the paper's Q_B puts its values.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field
from typing import Protocol

from ucql.actions import ACTION_SPECS, Action, ActionDecoder
from ucql.agent import UCQLAgent
from ucql.devices import Robot
from ucql.reward import RewardFunction, RewardTerms
from ucql.states import PasserbyState, double_markov_index

__all__ = ["ActionRecord", "NullRecorder", "Percept", "Perception", "Recorder", "Runtime"]

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class Percept:
    """What perception + estimation say about the lobby at one tick."""

    state: PasserbyState  # the addressed passerby's current state (NOT_FOUND when nobody)
    target_id: int | None = None  # a track id, stable while the person is tracked
    target_position: tuple[float, float, float] | None = None  # head, robot frame, metres
    reason: str = ""  # why this person was chosen (several people in view)


class Perception(Protocol):
    def perceive(self, t: float) -> Percept | None:
        """None when no observation arrived this tick (the runtime skips it, the robot waits)."""
        ...


@dataclass(frozen=True)
class ActionRecord:
    t_start: float
    t_end: float
    action: Action
    s_start: int
    s_end: int
    target_id: int | None
    reward: RewardTerms | None  # None when the action was not executed
    executed: bool = True
    interrupted: bool = False  # a0 ended early by a state change


class Recorder(Protocol):
    def on_tick(self, t: float, percept: Percept, state: int) -> None: ...

    def on_action_start(
        self, t: float, action: Action, state: int, target_id: int | None, executed: bool
    ) -> None: ...

    def on_action_end(self, record: ActionRecord) -> None: ...

    def on_event(self, t: float, message: str) -> None: ...


class NullRecorder:
    def on_tick(self, t: float, percept: Percept, state: int) -> None:
        pass

    def on_action_start(
        self, t: float, action: Action, state: int, target_id: int | None, executed: bool
    ) -> None:
        pass

    def on_action_end(self, record: ActionRecord) -> None:
        pass

    def on_event(self, t: float, message: str) -> None:
        log.info("t=%.2f %s", t, message)


@dataclass
class _Running:
    action: Action
    t_start: float
    s_start: int
    cur_start: PasserbyState
    duration: float
    target_id: int | None


@dataclass
class RuntimeStats:
    ticks: int = 0
    skipped_ticks: int = 0
    actions: int = 0
    updates: int = 0
    failed_actions: int = 0
    per_action: dict[Action, int] = field(default_factory=lambda: {a: 0 for a in Action})


class Runtime:
    def __init__(
        self,
        perception: Perception,
        agent: UCQLAgent,
        robot: Robot,
        reward: RewardFunction | None = None,
        decoder: ActionDecoder | None = None,
        recorder: Recorder | None = None,
    ) -> None:
        self.perception = perception
        self.agent = agent
        self.robot = robot
        self.reward = reward or RewardFunction()
        self.decoder = decoder or ActionDecoder()
        self.recorder = recorder or NullRecorder()
        self.prev_state = PasserbyState.NOT_FOUND
        self.state_index = double_markov_index(0, 0)
        self.running: _Running | None = None
        self.stats = RuntimeStats()

    @property
    def action_end_time(self) -> float | None:
        """When the running action will have lasted its nominal duration (for fast-forwarding)."""
        return None if self.running is None else self.running.t_start + self.running.duration

    def tick(self, t: float) -> Percept | None:
        percept = self.perception.perceive(t)
        if percept is None:
            self.stats.skipped_ticks += 1
            self.recorder.on_event(t, "no observation this tick: skipped, robot waits")
            return None
        self.stats.ticks += 1
        cur = PasserbyState(percept.state)
        s = double_markov_index(self.prev_state, cur)
        self.state_index = s
        self.recorder.on_tick(t, percept, s)
        if self.running is not None and self._finished(t, cur):
            self._finish(t, s)
        if self.running is None:
            self._start(t, s, cur, percept)
        self.prev_state = cur
        return percept

    def _finished(self, t: float, cur: PasserbyState) -> bool:
        run = self.running
        assert run is not None
        if run.action == Action.WAIT and cur != run.cur_start:
            return True
        if t + 1e-9 < run.t_start + run.duration:
            return False
        return not self.robot.status().busy

    def _finish(self, t: float, s_now: int, executed: bool = True) -> None:
        run = self.running
        assert run is not None
        terms = self.reward.terms(run.s_start, run.action, s_now)
        self.agent.update(run.s_start, run.action, terms.total, s_now)
        self.stats.updates += 1
        interrupted = run.action == Action.WAIT and t + 1e-9 < run.t_start + run.duration
        self.recorder.on_action_end(
            ActionRecord(
                run.t_start,
                t,
                run.action,
                run.s_start,
                s_now,
                run.target_id,
                terms,
                executed,
                interrupted,
            )
        )
        self.running = None

    def _start(self, t: float, s: int, cur: PasserbyState, percept: Percept) -> None:
        action = self.agent.select(s)
        command = self.decoder.decode(action, percept.target_position)
        ok = self.robot.execute(command)
        self.recorder.on_action_start(t, action, s, percept.target_id, ok)
        if not ok:
            # Not executed: no update (nothing happened to learn from); try again next tick.
            self.stats.failed_actions += 1
            self.recorder.on_event(t, f"robot did not take {action.symbol}: action not executed")
            return
        self.stats.actions += 1
        self.stats.per_action[action] += 1
        duration = max(command.total_duration, ACTION_SPECS[action].duration)
        self.running = _Running(action, t, s, cur, duration, percept.target_id)

    def abort(self, t: float, reason: str) -> None:
        """The robot lost the action (connection dropped): forget it without learning."""
        if self.running is not None:
            run = self.running
            self.recorder.on_action_end(
                ActionRecord(
                    run.t_start, t, run.action, run.s_start, run.s_start, run.target_id, None, False
                )
            )
            self.recorder.on_event(t, f"{run.action.symbol} aborted: {reason}")
            self.running = None
