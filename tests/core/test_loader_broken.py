"""The broken-tree corpus: every file in tests/data/broken/ fails with exactly its .expected text.

Each ``.expected`` holds the diagnostics as ``tracer-bt validate`` prints them (file:line:column:
key path: message (hint)), one per line, for a load run from inside the corpus folder.
"""

import pathlib

import pytest

from tracer_bt.errors import TreeLoadError
from tracer_bt.loader import load_tree, validate_files

from .loader_skills import SKILLS

CORPUS = pathlib.Path(__file__).parent.parent / "data" / "broken"
CASES = sorted(p.name for p in CORPUS.glob("*.yaml"))


def test_corpus_is_large_enough():
    assert len(CASES) >= 15
    assert all((CORPUS / name).with_suffix(".expected").is_file() for name in CASES)


@pytest.mark.parametrize("name", CASES)
def test_broken_file_reports_expected_diagnostics(name, monkeypatch):
    monkeypatch.chdir(CORPUS)
    expected = (CORPUS / name).with_suffix(".expected").read_text().splitlines()
    with pytest.raises(TreeLoadError) as info:
        load_tree(name, skills=SKILLS)
    assert [str(d) for d in info.value.diagnostics] == expected
    assert str(info.value) == "\n".join(expected)
    for diagnostic in info.value.diagnostics:  # every one is located
        assert diagnostic.file.endswith(".yaml") and diagnostic.line >= 1 and diagnostic.column >= 1


def test_validate_files_collects_every_file(monkeypatch):
    monkeypatch.chdir(CORPUS)
    found = validate_files(CASES, skills=SKILLS)
    expected = sum(
        len((CORPUS / n).with_suffix(".expected").read_text().splitlines()) for n in CASES
    )
    assert len(found) == expected
    assert {d.file for d in found} >= set(CASES) - {"error_in_subtree.yaml", "include_cycle.yaml"}
