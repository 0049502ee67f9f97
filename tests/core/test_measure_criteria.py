"""Measure criteria stated once: the comparison, the printed line and the docs come from them."""

import pytest

from tracer_bt.protocols import Measure
from tracer_bt.result import measure_line
from tracer_bt.vocabulary.measures import (
    CRITERIA,
    MEASURE_NAMES,
    AllOf,
    Band,
    Bound,
    describe,
    judge,
    verdict_line,
)


def test_bound_band_and_all_of_judge_and_print_what_they_compare():
    assert Bound("error", "<", 0.1).holds({"error": 0.099})
    assert not Bound("error", "<", 0.1).holds({"error": 0.1})  # strict
    assert Bound("iou", ">=", 0.8).holds({"iou": 0.8})
    band = Band("coverage", 0.25, 0.7)
    assert band.holds({"coverage": 0.25}) and band.holds({"coverage": 0.7})
    assert not band.holds({"coverage": 0.71})
    assert band.text() == "0.25 <= coverage <= 0.7"
    assert band.text({"coverage": 0.2618}) == "coverage 0.2618 in [0.25, 0.7]"
    both = AllOf((Bound("error", "<", 0.1), Bound("iou", ">=", 0.8)))
    assert both.figures == ("error", "iou")
    assert not both.holds({"error": 0.05, "iou": 0.7})
    assert both.text() == "error < 0.1 and iou >= 0.8"


def test_an_unknown_comparison_is_refused():
    with pytest.raises(ValueError, match="Bound op must be one of <, <=, >, >=, got '=<'"):
        Bound("error", "=<", 0.1)


def test_every_measure_has_one_criterion_and_the_doc_lists_it():
    assert set(MEASURE_NAMES) == set(CRITERIA)
    text = describe()
    for name, criterion in CRITERIA.items():
        assert f"``{name}``: {criterion.text()}" in text


def test_the_printed_line_marks_the_failing_part_and_never_contradicts_the_verdict():
    figures = {"error": 0.26, "iou": 0.85}
    passed = judge("final_fold", figures)
    line = verdict_line("final_fold", figures, passed)
    assert not passed
    assert line == "final_fold: error 0.26 < 0.1 (fails) and iou 0.85 >= 0.8: FAIL"
    ok = {"error": 0.043, "iou": 0.86}
    assert verdict_line("final_fold", ok, judge("final_fold", ok)) == (
        "final_fold: error 0.043 < 0.1 and iou 0.86 >= 0.8: pass"
    )


def test_a_run_prints_the_measure_from_its_criterion():
    m = Measure("lifted", 0.95, 0.9, True, {"lifted": 0.95})
    assert measure_line(m) == "lifted: lifted 0.95 >= 0.9: pass"
    # a measure the vocabulary does not know (a test backend's own) prints value and threshold
    assert measure_line(Measure("moved", 0.2, 0.5, False)) == "moved = 0.2 (threshold 0.5): FAIL"
