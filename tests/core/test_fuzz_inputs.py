"""Fuzzing the readers of untrusted input: tree files, expressions, journals.

Each reader may fail only with its documented error (TreeLoadError, ExprError, JournalError),
within a bounded time (hypothesis' deadline: generous, the test machine is shared) and bounded
memory (tracemalloc's peak).
"""

import io
import json
import pathlib
import random
import tempfile
import tracemalloc

import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from tracer_bt.errors import TreeLoadError
from tracer_bt.expr import ExprError, parse
from tracer_bt.loader import NODE_KINDS, load_tree, validate_files

from .loader_skills import SKILLS

SCRATCH = pathlib.Path(tempfile.mkdtemp(prefix="tracer-bt-fuzz-"))
TACOT = (pathlib.Path(__file__).parents[2] / "trees" / "tacot.yaml").read_text(encoding="utf-8")
MEMORY_LIMIT = 64 * 2**20  # bytes allocated at the peak of one load
FUZZ = settings(
    max_examples=60, deadline=10_000, suppress_health_check=[HealthCheck.too_slow], database=None
)


def load_bounded(text: str) -> None:
    """Load ``text`` as a tree file: a tree or TreeLoadError, under the memory limit."""
    path = SCRATCH / "fuzz.yaml"
    path.write_text(text, encoding="utf-8")
    tracemalloc.start()
    try:
        load_tree(str(path), skills=SKILLS)
    except TreeLoadError as exc:
        assert exc.diagnostics and all(str(d) for d in exc.diagnostics)
    finally:
        _, peak = tracemalloc.get_traced_memory()
        tracemalloc.stop()
    assert peak < MEMORY_LIMIT


KEYS = st.sampled_from(
    sorted({*NODE_KINDS, "tree", "root", "params", "blackboard", "task", "children", "memory"})
    + ["name", "expr", "condition", "branch", "child", "attempts", "type", "default", "x"]
)
SCALARS = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(min_value=-(10**30), max_value=10**30),
    st.floats(allow_nan=True),
    st.text(max_size=12),
    st.sampled_from(["true", "n > 1", "$x", "((", "\x1b[31m", "*a", "&a", "tacot.yaml"]),
)
DOCUMENTS = st.recursive(
    SCALARS,
    lambda inner: st.one_of(st.lists(inner, max_size=4), st.dictionaries(KEYS, inner, max_size=4)),
    max_leaves=30,
)


@FUZZ
@given(st.text(max_size=400))
def test_any_text_loads_or_fails_with_diagnostics(text):
    load_bounded(text)


@FUZZ
@given(DOCUMENTS)
def test_any_yaml_document_loads_or_fails_with_diagnostics(document):
    load_bounded(yaml.safe_dump({"tree": "fuzz", "root": document}, allow_unicode=True))


@FUZZ
@given(st.randoms(use_true_random=False), st.integers(min_value=1, max_value=8))
def test_a_mangled_real_tree_validates_without_raising(rng: random.Random, edits: int):
    text = list(TACOT)
    for _ in range(edits):
        at = rng.randrange(len(text))
        action = rng.choice(["drop", "dup", "char"])
        if action == "drop":
            del text[at : at + rng.randint(1, 20)]
        elif action == "dup":
            text[at:at] = text[at : at + rng.randint(1, 200)]
        else:
            text[at:at] = rng.choice(["\t", ":", "- ", "&x ", "*x", "{", "]", "'", "\n  ", "\x00"])
    path = SCRATCH / "mangled.yaml"
    path.write_text("".join(text), encoding="utf-8")
    for d in validate_files([str(path)], skills=SKILLS):
        assert d.file == str(path) and d.message


EXPR_ALPHABET = st.sampled_from(
    list(" ()[],=<>!-.'\"0123456789_") + ["a", "b", "n", "and ", "or ", "not ", "in ", "null"]
)


@settings(max_examples=300, deadline=5_000, database=None)
@given(st.lists(EXPR_ALPHABET, max_size=60).map("".join))
def test_any_expression_parses_or_raises_expr_error_and_then_evaluates(source):
    try:
        expression = parse(source)
    except ExprError as exc:
        assert 0 <= exc.offset <= len(source) and exc.message
        return
    for value in (None, 1, "a", (1, 2), 2.5):
        assert expression.compile(lambda name, v=value: lambda: v)() in (True, False)


@settings(max_examples=5, deadline=10_000, database=None)
@given(st.integers(min_value=100, max_value=3000), st.sampled_from(["(", "not ", "["]))
def test_deep_expressions_end_in_expr_error(depth, opener):
    closer = {"(": ")", "not ": "", "[": "]"}[opener]
    try:
        parse(opener * depth + "1" + closer * depth)
    except ExprError as exc:
        assert "nested more than" in exc.message
    else:
        raise AssertionError("no depth bound")


RECORD_VALUES = st.recursive(
    st.one_of(
        st.none(),
        st.booleans(),
        st.integers(min_value=-(10**12), max_value=10**12),
        st.floats(allow_nan=False),
        st.text(max_size=8),
    ),
    lambda inner: st.one_of(
        st.lists(inner, max_size=3), st.dictionaries(st.text(max_size=5), inner, max_size=3)
    ),
    max_leaves=8,
)
RECORDS = st.one_of(
    st.fixed_dictionaries(
        {
            "type": st.sampled_from(["status", "label", "outcome", "event", "summary", "halt", 5]),
            "tick": st.one_of(st.integers(-5, 50), st.text(max_size=3), st.none(), st.floats()),
            "t": st.one_of(st.floats(), st.text(max_size=3), st.integers(-5, 10**12)),
            "node": st.one_of(st.sampled_from(["r", "r/a", "r/b"]), RECORD_VALUES),
        },
        optional={"new": RECORD_VALUES, "old": RECORD_VALUES, "reason": RECORD_VALUES},
    ),
    RECORD_VALUES,
)
HEADER = {
    "type": "header",
    "format": 1,
    "tree": "fuzz",
    "structure": [
        {
            "path": "r",
            "name": "r",
            "kind": "sequence",
            "cls": "Sequence",
            "children": ["r/a", "r/b"],
        },
        {"path": "r/a", "name": "a", "kind": "leaf", "cls": "Check", "children": []},
        {"path": "r/b", "name": "b", "kind": "leaf", "cls": "Check", "children": []},
    ],
}


@settings(max_examples=100, deadline=10_000, database=None)
@given(st.lists(st.one_of(RECORDS.map(json.dumps), st.text(max_size=20)), max_size=25))
def test_any_journal_replays_or_raises_journal_error(lines):
    from tracer_bt.journal import JournalError
    from tracer_bt.replay import Replay, play

    path = SCRATCH / "journal.jsonl"
    path.write_text("\n".join([json.dumps(HEADER), *lines]) + "\n", encoding="utf-8")
    try:
        replay = Replay(path)
    except JournalError:
        return
    out = io.StringIO()
    play(replay, out, speed=1000.0)
    play(replay, out, at=3)
    assert out.getvalue() and "\x1b" not in out.getvalue()
