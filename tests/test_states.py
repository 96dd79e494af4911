import pytest

from ucql.states import (
    N_STATES,
    PasserbyState,
    double_markov_index,
    double_markov_pair,
    state_label,
)


def test_there_are_seven_passerby_states_in_the_papers_order():
    assert [s.name for s in PasserbyState] == [
        "NOT_FOUND",
        "PASSING_BY",
        "LOOK_AT",
        "HESITATING",
        "APPROACHING",
        "ESTABLISHED",
        "LEAVING",
    ]
    assert [int(s) for s in PasserbyState] == list(range(7))


def test_double_markov_index_is_seven_times_previous_plus_current():
    for prev in range(7):
        for cur in range(7):
            assert double_markov_index(prev, cur) == 7 * prev + cur
    assert N_STATES == 49


def test_double_markov_pair_inverts_the_index():
    for index in range(49):
        prev, cur = double_markov_pair(index)
        assert double_markov_index(prev, cur) == index


def test_s01_means_previously_not_found_now_passing_by():
    assert state_label(1, long=True) == "s_01 Not Found->Passing By"
    assert state_label(double_markov_index(5, 6)) == "s_56"


@pytest.mark.parametrize("bad", [(-1, 0), (0, 7), (7, 7)])
def test_out_of_range_states_are_rejected(bad):
    with pytest.raises(ValueError):
        double_markov_index(*bad)
