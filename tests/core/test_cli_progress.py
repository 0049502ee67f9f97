"""A quiet or piped run still shows progress; the library logs through logging (-v / -q)."""

import logging
import re
from pathlib import Path

import pytest

import tracer_bt.testing  # noqa: F401  (registers the test-double skills for in-process calls)
from tracer_bt.cli import main

SCRIPTED = str(Path(__file__).parent / "data" / "scripted_task.yaml")
ARGS = ["run", SCRIPTED, "--backend", "fake", "--vlm", "scripted",
        "--set", "vlm_answers.category=towel", "--seed", "1"]  # fmt: skip


@pytest.fixture(autouse=True)
def _in_tmp(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)


def test_a_quiet_run_prints_each_action_with_its_elapsed_time(capsys):
    assert main([*ARGS, "--quiet"]) == 0
    lines = capsys.readouterr().out.splitlines()
    # fake_move at 1 rad/s over 0.6 rad: 0.60 s of tree time (30 ticks at 50 Hz)
    assert lines[1] == "t=   0.02s  start  move arm (skill fake_move)"
    assert re.fullmatch(
        r"t=   0\.62s  done   move arm: SUCCESS in 0\.60 s \(wall \d+\.\d\d s\)", lines[2]
    )
    assert lines[3] == "scripted_task: SUCCESS"


def test_a_piped_run_says_how_long_each_node_ran(capsys):
    assert main(ARGS) == 0
    out = capsys.readouterr().out
    assert "TA-CoT/structure layer/towel?/move arm: RUNNING -> SUCCESS after 0.60 s" in out


def test_the_library_logs_and_the_cli_sets_the_level(capsys, caplog):
    caplog.set_level(logging.DEBUG)
    assert main([*ARGS, "--quiet"]) == 0
    assert not [
        r for r in caplog.records if r.name.startswith("tracer_bt") and r.levelno < logging.WARNING
    ]
    caplog.clear()
    assert main([*ARGS, "--quiet", "-v"]) == 0  # -q before -v: -q wins
    assert not [r for r in caplog.records if r.levelno < logging.WARNING]
    caplog.clear()
    assert main([*ARGS, "-vv"]) == 0
    messages = [r.getMessage() for r in caplog.records if r.name.startswith("tracer_bt")]
    assert any(m.startswith("run folder ") for m in messages)
    assert any(m.startswith("loaded ") and "node(s)" in m for m in messages)  # debug
    out = capsys.readouterr().out
    assert "run folder" not in out.splitlines()[0]  # logs are not printed to the run's stream
    assert logging.getLogger("tracer_bt").level == logging.NOTSET  # restored after main
