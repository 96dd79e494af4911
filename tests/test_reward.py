import pytest

from ucql.actions import Action
from ucql.config import from_mapping
from ucql.errors import ConfigError
from ucql.reward import RewardConfig, RewardFunction
from ucql.states import PasserbyState as P
from ucql.states import double_markov_index as s


def test_waiting_earns_no_intrinsic_value():
    r = RewardFunction()
    assert r.terms(s(1, 1), Action.WAIT, s(1, 1)).intrinsic == 0.0


def test_non_wait_actions_earn_their_configured_intrinsic_value():
    r = RewardFunction(RewardConfig(action_values={Action.GREET: 0.7}))
    assert r.terms(s(1, 1), Action.GREET, s(1, 1)).total == pytest.approx(0.7)
    assert r.terms(s(1, 1), Action.BLINK, s(1, 1)).total == 0.0


def test_turning_away_after_paying_attention_is_penalised():
    r = RewardFunction(RewardConfig(action_values={}, discomfort={"look_at->leaving": 3.0}))
    terms = r.terms(s(1, 2), Action.GREET, s(2, 6))
    assert terms.discomfort == 3.0 and terms.total == -3.0


def test_moving_toward_the_goal_earns_per_rank_plus_the_established_bonus():
    r = RewardFunction(
        RewardConfig(action_values={}, goal_value_per_rank=1.0, goal_bonus={P.ESTABLISHED: 10.0})
    )
    assert r(s(0, 2), Action.LOOK_AT, s(2, 3)) == pytest.approx(1.0)
    assert r(s(3, 4), Action.EXPLAIN_SERVICE, s(4, 5)) == pytest.approx(11.0)
    assert r(s(4, 5), Action.WAIT, s(5, 4)) == 0.0  # moving away from the goal earns nothing


def test_the_current_component_of_the_double_markov_state_is_compared():
    r = RewardFunction(RewardConfig(action_values={}))
    assert r(s(0, 2), Action.WAIT, s(6, 2)) == 0.0  # same current state: no shaping


def test_reward_config_loads_from_yaml_style_mappings_with_action_symbols():
    cfg = from_mapping(
        RewardConfig,
        {"action_values": {"a1": -1.0, "blink": 0.1}, "goal_bonus": {"established": 4}},
    )
    assert cfg.action_values == {Action.GREET: -1.0, Action.BLINK: 0.1}
    assert cfg.goal_bonus == {P.ESTABLISHED: 4.0}


@pytest.mark.parametrize(
    "data,key",
    [
        ({"action_values": {"a0": 1.0}}, "reward.action_values"),
        ({"discomfort": {"look_at->nowhere": 1.0}}, "reward.discomfort"),
        ({"discomfort": {"look_at->leaving": -1.0}}, "reward.discomfort"),
        ({"goal_rank": {"established": 1}}, "reward.goal_rank"),
        ({"bonus": 1}, "reward.bonus"),
    ],
)
def test_bad_reward_settings_name_the_key(data, key):
    with pytest.raises(ConfigError) as err:
        from_mapping(RewardConfig, data, file="s.yaml", path="reward")
    assert str(err.value).startswith(f"s.yaml: {key}")


def test_a_lucky_explanation_to_someone_who_keeps_hesitating_erodes_within_a_few_loops():
    """Why explaining costs 5 by default: with alpha = 0.5 a hesitating person who stays
    hesitating through the explanation (s_33 -a8-> s_33) moves Q(s_33, a8) to about itself
    minus half the cost. After one early success the value must fall below waiting's (0, never
    tried) within a few such loops, or softmax never tries waiting there again."""
    from ucql.agent import AgentConfig, UCQLAgent, initial_q_function

    reward = RewardFunction()
    agent = UCQLAgent(AgentConfig(), None, initial_q_function())
    hh, established = s(3, 3), s(3, 5)
    success = reward(hh, Action.EXPLAIN_SERVICE, established)
    agent.update(hh, Action.EXPLAIN_SERVICE, success, established)
    lucky = agent.q[hh, Action.EXPLAIN_SERVICE]
    assert lucky > 4.0
    loops = 0
    while agent.q[hh, Action.EXPLAIN_SERVICE] > agent.q[hh, Action.WAIT]:
        agent.update(hh, Action.EXPLAIN_SERVICE, reward(hh, Action.EXPLAIN_SERVICE, hh), hh)
        loops += 1
    assert loops <= 3
