"""Property tests: the expression language agrees with Python's precedence where both apply,
and no input string makes the parser fail with anything but ExprError."""

from hypothesis import given, settings
from hypothesis import strategies as st

from tracer_bt.expr import ExprError, evaluate, parse

VALUES = {"a": 1, "b": 2, "c": 3}
names = st.sampled_from(sorted(VALUES))
ints = st.integers(min_value=-3, max_value=4).map(str)
lists = st.lists(st.integers(min_value=0, max_value=4), min_size=0, max_size=3).map(
    lambda xs: "[" + ", ".join(map(str, xs)) + "]"
)
operand = st.one_of(names, ints)
comparison = st.one_of(
    st.tuples(operand, st.sampled_from(["==", "!=", "<", "<=", ">", ">="]), operand).map(" ".join),
    st.tuples(operand, st.sampled_from(["in", "not in"]), lists).map(" ".join),
    st.sampled_from(["true", "false"]),
)


def combine(children):
    return st.one_of(
        st.tuples(children, st.sampled_from(["and", "or"]), children).map(" ".join),
        children.map(lambda e: f"not {e}"),
        children.map(lambda e: f"({e})"),
    )


expressions = st.recursive(comparison, combine, max_leaves=8)


@settings(max_examples=300, deadline=None)
@given(expressions)
def test_agrees_with_python_on_null_free_expressions(source):
    python = source.replace("true", "True").replace("false", "False")
    expected = bool(eval(python, {"__builtins__": {}}, dict(VALUES)))  # the oracle only
    assert evaluate(source, VALUES) is expected


@settings(max_examples=300, deadline=None)
@given(st.text(alphabet=st.characters(codec="ascii"), max_size=30))
def test_arbitrary_text_parses_or_raises_expr_error(source):
    try:
        expression = parse(source)
    except ExprError as exc:
        assert 0 <= exc.offset <= len(source)
        return
    assert all(not name.startswith("__") for name in expression.names)
