import numpy as np
import pytest

from ucql.actions import Action
from ucql.agent import AgentConfig, UCQLAgent, initial_q_function, softmax_probabilities
from ucql.states import double_markov_index as s


def test_initial_q_matches_algorithm_5_entry_by_entry():
    q = initial_q_function()
    expected = np.zeros((49, 10))
    for j in range(1, 6):
        expected[7 * 0 + j, 1] = 1.0  # Q(s_0j, a1) = q_C
    for i in range(1, 5):
        expected[7 * i + 5, 8] = 5.0  # Q(s_i5, a8) = q_H
    expected[7 * 5 + 6, 9] = 5.0  # Q(s_56, a9)
    expected[7 * 5 + 0, 9] = 5.0  # Q(s_50, a9)
    assert q.shape == (49, 10) and q.dtype == np.float64
    np.testing.assert_array_equal(q, expected)
    assert q[s(0, 0)].sum() == 0.0 and q[s(0, 6), 1] == 0.0 and q[s(5, 5), 8] == 0.0


def test_initial_q_takes_q_c_and_q_h():
    q = initial_q_function(q_c=2.0, q_h=7.0)
    assert q[s(0, 3), Action.GREET] == 2.0 and q[s(2, 5), Action.EXPLAIN_SERVICE] == 7.0


def test_one_update_applies_algorithm_2_arithmetic():
    agent = UCQLAgent(AgentConfig(), np.random.default_rng(0))
    s_a, s_c = s(0, 1), s(1, 5)
    agent.q[s_a, Action.GREET] = 1.0
    agent.q[s_c] = 0.0
    agent.q[s_c, Action.EXPLAIN_SERVICE] = 5.0
    agent.update(s_a, Action.GREET, reward=2.0, s_now=s_c)
    # (1 - 0.5) * 1 + 0.5 * (2 + 0.999 * 5)
    assert agent.q[s_a, Action.GREET] == pytest.approx(0.5 + 0.5 * (2.0 + 0.999 * 5.0))
    assert agent.update_counts[s_a] == 1
    assert agent.temperatures[s_a] == pytest.approx(0.98)
    assert agent.temperatures[s_c] == 1.0  # only the updated state cools


def test_temperature_decays_by_k_t_per_update_until_the_floor_rule_holds_it():
    agent = UCQLAgent(AgentConfig(), np.random.default_rng(0))
    temps = []
    for _ in range(400):
        agent.update(3, Action.WAIT, 0.0, 3)
        temps.append(agent.temperatures[3])
    t = 1.0
    for n in range(400):
        t = t if t < 0.01 else 0.98 * t
        assert temps[n] == pytest.approx(t)
    first_below = next(n for n, v in enumerate(temps) if v < 0.01)
    assert first_below == int(np.ceil(np.log(0.01) / np.log(0.98))) - 1
    assert temps[-1] == temps[first_below] and 0.0098 < temps[-1] < 0.01


def test_learning_off_leaves_q_and_temperatures_untouched():
    agent = UCQLAgent(AgentConfig(learning=False), np.random.default_rng(0))
    q0 = agent.q.copy()
    agent.update(1, Action.GREET, 10.0, 2)
    np.testing.assert_array_equal(agent.q, q0)
    assert agent.temperatures[1] == 1.0


@pytest.mark.parametrize("temperature", [1.0, 0.1, 0.01, 1e-4, 1e-8])
def test_softmax_is_finite_and_normalised_at_any_temperature(temperature):
    row = np.array([0.0, 1.0, 5.0, 5.0 - 1e-6, -3.0, 0, 0, 0, 0, 0])
    p = softmax_probabilities(row, temperature)
    assert np.all(np.isfinite(p)) and p.sum() == pytest.approx(1.0)
    if temperature <= 1e-4:
        assert p[2] + p[3] == pytest.approx(1.0)


def test_softmax_matches_the_papers_equation_at_t_1():
    row = initial_q_function()[s(0, 1)]
    p = softmax_probabilities(row, 1.0)
    assert p[Action.GREET] == pytest.approx(np.e / (np.e + 9))
    assert p[Action.WAIT] == pytest.approx(1 / (np.e + 9))


def test_the_same_seed_gives_the_same_action_sequence():
    def run(seed):
        agent = UCQLAgent(AgentConfig(), np.random.default_rng(seed))
        return [agent.select(st % 49) for st in range(200)]

    assert run(7) == run(7)
    assert run(7) != run(8)


def test_selection_frequencies_follow_the_softmax_probabilities():
    agent = UCQLAgent(AgentConfig(), np.random.default_rng(1))
    draws = np.bincount([agent.select(s(0, 2)) for _ in range(20000)], minlength=10) / 20000
    np.testing.assert_allclose(draws, agent.action_probabilities(s(0, 2)), atol=0.012)


def test_greedy_picks_the_best_action_and_epsilon_greedy_explores():
    greedy = UCQLAgent(AgentConfig(policy="greedy"), np.random.default_rng(0))
    assert all(greedy.select(s(4, 5)) == Action.EXPLAIN_SERVICE for _ in range(50))
    eps = UCQLAgent(AgentConfig(policy="epsilon_greedy", epsilon=0.5), np.random.default_rng(0))
    picks = [eps.select(s(4, 5)) for _ in range(2000)]
    share = picks.count(Action.EXPLAIN_SERVICE) / len(picks)
    assert share == pytest.approx(0.5 + 0.05, abs=0.04)


@pytest.mark.parametrize(
    "field,value", [("alpha", 0.0), ("gamma", 1.5), ("k_t", 0.0), ("t_min", -1.0), ("epsilon", 2.0)]
)
def test_agent_config_rejects_out_of_range_parameters(field, value):
    with pytest.raises(ValueError, match=field):
        AgentConfig(**{field: value})


def test_an_empty_lobby_ends_the_episode_for_bootstrapping_unless_configured_literally():
    agent = UCQLAgent(AgentConfig(), np.random.default_rng(0))
    agent.q[s(0, 0), Action.WAIT] = 8.0
    agent.update(s(1, 1), Action.GREET, -1.0, s(0, 0))
    assert agent.q[s(1, 1), Action.GREET] == pytest.approx(0.5 * -1.0)
    literal = UCQLAgent(AgentConfig(terminal_empty=False), np.random.default_rng(0))
    literal.q[s(0, 0), Action.WAIT] = 8.0
    literal.update(s(1, 1), Action.GREET, -1.0, s(0, 0))
    assert literal.q[s(1, 1), Action.GREET] == pytest.approx(0.5 * (-1.0 + 0.999 * 8.0))
