import math

import pytest

from ucql.stats import ConfusionMatrix, one_sided_proportion_test

BEFORE = ConfusionMatrix(tp=11, fp=59, fn=0, tn=17)
AFTER = ConfusionMatrix(tp=7, fp=23, fn=0, tn=92)


def test_accuracies_on_the_papers_matrices():
    assert round(BEFORE.accuracy, 3) == 0.322 and BEFORE.episodes == 87
    assert round(AFTER.accuracy, 3) == 0.811 and AFTER.episodes == 122


def test_the_one_sided_pooled_test_gives_the_papers_p_value():
    test = one_sided_proportion_test(BEFORE, AFTER)
    assert test.p_value == pytest.approx(4.46e-13, rel=0.005)
    assert test.z == pytest.approx(7.146, abs=0.001)


def test_the_test_is_one_sided():
    assert one_sided_proportion_test(AFTER, BEFORE).p_value == pytest.approx(1 - 4.46e-13)
    assert one_sided_proportion_test(BEFORE, BEFORE).p_value == pytest.approx(0.5)


def test_confusion_cells_follow_the_papers_definition():
    assert ConfusionMatrix.cell(called=True, used=True) == "tp"
    assert ConfusionMatrix.cell(called=True, used=False) == "fp"
    assert ConfusionMatrix.cell(called=False, used=True) == "fn"
    assert ConfusionMatrix.cell(called=False, used=False) == "tn"
    m = ConfusionMatrix.from_outcomes(
        [(True, True), (True, False), (False, True), (False, False), (False, False)]
    )
    assert (m.tp, m.fp, m.fn, m.tn) == (1, 1, 1, 2)


def test_an_empty_matrix_has_no_accuracy_rather_than_a_made_up_one():
    assert math.isnan(ConfusionMatrix().accuracy)
    with pytest.raises(ValueError):
        one_sided_proportion_test(ConfusionMatrix(), AFTER)


def test_negative_counts_are_rejected():
    with pytest.raises(ValueError, match="fp"):
        ConfusionMatrix(1, -1, 0, 0)
