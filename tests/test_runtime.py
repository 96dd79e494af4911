import numpy as np

from ucql.actions import Action
from ucql.agent import AgentConfig, UCQLAgent
from ucql.devices import RobotCommand, RobotStatus
from ucql.reward import RewardConfig, RewardFunction
from ucql.runtime import Percept, Runtime
from ucql.states import PasserbyState as P
from ucql.states import double_markov_index as s


class ScriptedPerception:
    def __init__(self, script):
        self.script = script  # list of (t_from, state)

    def perceive(self, t):
        state = P.NOT_FOUND
        for t_from, st in self.script:
            if t >= t_from:
                state = st
        if state is None:
            return None
        return Percept(state, target_id=1 if state else None, target_position=(2.0, 0.0, 0.9))


class ClockRobot:
    def __init__(self, accept=True):
        self.t = 0.0
        self.busy_until = 0.0
        self.accept = accept
        self.commands: list[RobotCommand] = []

    def execute(self, command):
        if not self.accept:
            return False
        self.commands.append(command)
        self.busy_until = self.t + command.total_duration
        return True

    def status(self):
        return RobotStatus(busy=self.t < self.busy_until - 1e-9, joint_positions={})

    def stop(self):
        self.busy_until = self.t


class ListRecorder:
    def __init__(self):
        self.starts, self.ends, self.events = [], [], []

    def on_tick(self, t, percept, state):
        pass

    def on_action_start(self, t, action, state, target_id, executed):
        self.starts.append((t, action, state, executed))

    def on_action_end(self, record):
        self.ends.append(record)

    def on_event(self, t, message):
        self.events.append(message)


def run(script, agent, robot=None, until=20.0, dt=0.1, reward=None):
    robot = robot or ClockRobot()
    rec = ListRecorder()
    rt = Runtime(ScriptedPerception(script), agent, robot, reward=reward, recorder=rec)
    for k in range(int(until / dt) + 1):
        robot.t = k * dt
        rt.tick(k * dt)
    return rt, rec


def greedy(q_updates=None):
    agent = UCQLAgent(AgentConfig(policy="greedy"), np.random.default_rng(0))
    agent.q[:] = 0.0
    agent.q[:, Action.WAIT] = 0.1
    for (state, action), value in (q_updates or {}).items():
        agent.q[state, action] = value
    return agent


def test_wait_ends_early_when_a_passerby_appears_and_the_agent_chooses_in_s_0j():
    agent = greedy({(s(0, 1), Action.GREET): 1.0})
    _, rec = run([(2.0, P.PASSING_BY)], agent, until=6.0)
    assert rec.starts[0][1] == Action.WAIT
    assert rec.ends[0].interrupted and abs(rec.ends[0].t_end - 2.0) < 1e-6
    assert rec.starts[1][1] == Action.GREET and rec.starts[1][2] == s(0, 1)


def test_the_update_happens_only_after_the_running_action_has_finished():
    agent = greedy({(s(0, 1), Action.GREET): 1.0})
    agent.config = AgentConfig(policy="greedy")
    reward = RewardFunction(RewardConfig(action_values={Action.GREET: 0.5}))
    _, rec = run([(1.0, P.PASSING_BY)], agent, until=10.0, reward=reward)
    greet_end = next(r for r in rec.ends if r.action == Action.GREET)
    assert greet_end.t_end - greet_end.t_start >= 1.6 - 1e-6  # the greeting's duration
    assert greet_end.s_start == s(0, 1) and greet_end.s_end == s(1, 1)
    assert greet_end.reward.intrinsic == 0.5


def test_double_markov_state_pairs_the_previous_ticks_state_with_the_current_one():
    agent = greedy()
    rt, _ = run([(1.0, P.PASSING_BY), (3.0, P.LOOK_AT)], agent, until=3.0)
    assert rt.state_index == s(1, 2)
    rt.tick(3.1)
    assert rt.state_index == s(2, 2)


def test_a_robot_that_refuses_a_command_means_no_update_and_the_event_is_logged():
    agent = greedy()
    q0 = agent.q.copy()
    rt, rec = run(
        [(0.0, P.NOT_FOUND)],
        UCQLAgent(AgentConfig(), np.random.default_rng(0)),
        robot=ClockRobot(accept=False),
        until=1.0,
    )
    assert rt.stats.failed_actions > 0 and rt.stats.updates == 0
    assert any("not executed" in e for e in rec.events)
    assert (agent.q == q0).all()


def test_ticks_without_an_observation_are_skipped_and_logged():
    agent = greedy()
    rt, rec = run([(0.0, P.NOT_FOUND), (1.0, None)], agent, until=2.0)
    assert rt.stats.skipped_ticks == 11  # t = 1.0, 1.1, ..., 2.0
    assert any("skipped" in e for e in rec.events)
