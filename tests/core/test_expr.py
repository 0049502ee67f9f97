"""The expression language: precedence, membership, the null rule, and what it refuses."""

import pytest

from tracer_bt.expr import CONSTANTS, MULTI_STEP, SINGLE_STEP, ExprError, evaluate, parse

VALUES = {
    "a": 1,
    "b": 2,
    "s": "long",
    "unset": None,
    "flag": False,
    "items": ["x", "y"],
    **CONSTANTS,
}


@pytest.mark.parametrize(
    ("source", "expected"),
    [
        ("a == 1", True),
        ("a != 1", False),
        ("a < b", True),
        ("a >= b", False),
        ("b > 1.5", True),
        ("-1 < a", True),
        ('s == "long"', True),
        ("s == 'long'", True),
        ('s in ["long", "short"]', True),
        ('s not in ["long", "short"]', False),
        ('"x" in items', True),
        ('"z" not in items', True),
        ("not flag", True),
        ("not a == 1", False),  # not binds looser than ==
        # and binds tighter than or: true or (false and false)
        ("a == 1 or a == 2 and b == 3", True),
        ("(a == 1 or a == 2) and b == 3", False),
        ("not (a == 1 and b == 2)", False),
        ("flag or not flag and a == 1", True),
        ("true", True),
        ("null", False),
        ("a", True),
        ('"towel" in multi_step', True),
        ('"tissue" in single_step', True),
        ('"tissue" in multi_step', False),
    ],
)
def test_values_and_precedence(source, expected):
    assert evaluate(source, VALUES) is expected


@pytest.mark.parametrize(
    ("source", "expected"),
    [
        ("unset == null", True),
        ("unset != null", False),
        ("a != null", True),
        ('unset == "long"', False),
        ('unset != "long"', False),  # unknown is not "different": no gate accepts on it
        ("unset < 3", False),
        ("unset >= 3", False),
        ('unset in ["a"]', False),
        ('unset not in ["a"]', False),
        ('"a" in unset', False),
        ("not unset == 1", True),
        ("s < 3", False),  # mismatched types compare false instead of raising mid-tick
    ],
)
def test_null_and_mismatched_types_compare_false(source, expected):
    assert evaluate(source, VALUES) is expected


def test_names_are_collected_with_their_offsets():
    expression = parse('category in multi_step and sleeve == "long"')
    assert dict(expression.names) == {"category": 0, "multi_step": 12, "sleeve": 27}


def test_compiled_expression_reads_live_values():
    store = {"x": 1}
    predicate = parse("x >= 2").compile(lambda name: lambda: store[name])
    assert predicate() is False
    store["x"] = 3
    assert predicate() is True


@pytest.mark.parametrize(
    ("source", "message", "offset"),
    [
        ("__import__", "names starting with '__' are not allowed: '__import__'", 0),
        ("open(x)", "function calls are not allowed: open(...)", 0),
        ("a.__class__", "attribute access ('.') is not allowed", 1),
        ("s.upper", "attribute access ('.') is not allowed", 1),
        ("a = 1", "unexpected character '='", 2),
        ("a < b < 3", "chained comparisons are not supported", 6),
        ("(a == 1", "expected ')', found 'end of expression'", 7),
        ('"open', "unterminated string", 0),
        ("a == 1 b", "unexpected 'b' after a complete expression", 7),
        ("", "empty expression", 0),
        ("a ==", "expected a value (literal, name or '('), found 'end of expression'", 4),
        ("[a]", "list items must be literals", 1),
        ("lambda", "", 0),  # a plain name, caught later as unknown
    ],
)
def test_rejects(source, message, offset):
    if not message:
        assert evaluate(source, {"lambda": 1}) is True
        return
    with pytest.raises(ExprError) as info:
        parse(source)
    assert info.value.message == message
    assert info.value.offset == offset


def test_hints_for_python_spellings():
    with pytest.raises(ExprError) as info:
        parse("a == True")
    assert info.value.hint == "did you mean 'true'?"
    with pytest.raises(ExprError) as info:
        parse("a = 1")
    assert info.value.hint == "did you mean '=='?"


def test_unknown_name_in_evaluate():
    with pytest.raises(ExprError, match="unknown name 'nope'"):
        evaluate("nope == 1", {})


def test_agddo15_lists_partition_the_15_objects():
    assert len(MULTI_STEP) == 8 and len(SINGLE_STEP) == 7
    assert not set(MULTI_STEP) & set(SINGLE_STEP)
