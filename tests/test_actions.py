from ucql.actions import ACTION_SPECS, CALL_ACTIONS, N_ACTIONS, Action, ActionDecoder
from ucql.devices import SOTA_JOINT_NAMES


def test_there_are_ten_actions_a0_to_a9():
    assert N_ACTIONS == 10
    assert [a.symbol for a in Action] == [f"a{i}" for i in range(10)]


def test_wait_lasts_five_seconds_and_is_not_a_call():
    assert ACTION_SPECS[Action.WAIT].duration == 5.0
    assert Action.WAIT not in CALL_ACTIONS


def test_calls_are_exactly_the_actions_that_speak_to_the_passerby():
    assert {a for a in Action if ACTION_SPECS[a].utterance} == CALL_ACTIONS
    assert Action.GREET in CALL_ACTIONS and Action.SAY_EXCUSE_ME in CALL_ACTIONS
    assert Action.LOOK_AT not in CALL_ACTIONS and Action.BLINK not in CALL_ACTIONS


def test_every_action_has_a_description_and_a_positive_duration():
    for spec in ACTION_SPECS.values():
        assert spec.description and spec.duration > 0


def test_decoder_turns_speech_into_an_utterance_that_lasts_the_actions_duration():
    cmd = ActionDecoder().decode(Action.EXPLAIN_SERVICE, target=(2.0, 0.1, 0.9))
    assert cmd.utterance and cmd.utterance_duration == ACTION_SPECS[Action.EXPLAIN_SERVICE].duration
    assert cmd.look_at == (2.0, 0.1, 0.9)
    assert cmd.total_duration == ACTION_SPECS[Action.EXPLAIN_SERVICE].duration


def test_decoder_uses_only_sota_joints_and_never_speaks_for_gestures():
    decoder = ActionDecoder()
    for action in Action:
        cmd = decoder.decode(action, target=(1.0, 0.0, 1.0))
        assert set(cmd.joint_targets) <= set(SOTA_JOINT_NAMES)
        assert (cmd.utterance is not None) == (action in CALL_ACTIONS)
