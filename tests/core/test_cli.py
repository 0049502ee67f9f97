"""The command line: exit codes, clean messages for bad input, help, and halting on signals."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

import tracer_bt.testing  # noqa: F401  (registers the test-double skills for in-process calls)
from tracer_bt.cli import main

DATA = Path(__file__).parent / "data"
SCRIPTED = str(DATA / "scripted_task.yaml")
SLOW = str(DATA / "slow_task.yaml")


def cli(*args, timeout=60):
    """Run ``python -m tracer_bt`` in a fresh process (what a user's shell does)."""
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    return subprocess.run(
        [sys.executable, "-m", "tracer_bt", *args],
        capture_output=True,
        text=True,
        timeout=timeout,
        env=env,
    )


def test_every_verb_has_help_with_examples(capsys):
    for verb in ("run", "show", "validate", "trees", "skills", "replay"):
        with pytest.raises(SystemExit) as exit_info:
            main([verb, "--help"])
        assert exit_info.value.code == 0
        out = capsys.readouterr().out
        assert f"usage: tracer-bt {verb}" in out
        if verb in ("run", "show", "validate", "replay", "skills"):
            assert "examples:" in out


def test_validate_clean_file_exits_0(capsys):
    assert main(["validate", SCRIPTED]) == 0
    assert "ok: 1 file(s) valid" in capsys.readouterr().out


def test_validate_prints_every_error_of_every_file_and_exits_1(tmp_path, capsys):
    bad = tmp_path / "bad.yaml"
    bad.write_text(
        "tree: bad\nroot:\n  sequence:\n    memory: true\n    children:\n"
        "      - skill: {skill: scriptd}\n      - skill: {skill: scripted, params: {tiks: 2}}\n"
    )
    worse = tmp_path / "worse.yaml"
    worse.write_text("tree: worse\nroot:\n  sequnce: {memory: true, children: []}\n")
    assert main(["validate", str(bad), str(worse), SCRIPTED]) == 1
    out = capsys.readouterr().out
    assert "did you mean 'scripted'?" in out
    assert "tiks" in out
    assert "sequnce" in out
    assert f"{bad}:6:" in out  # file:line of the unknown skill
    assert "in 2 of 3 file(s)" in out


def test_validate_names_missing_files_without_a_fake_position(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "fold_towl.yaml").write_text("tree: fold_towl\nroot: {check: {expr: 'true'}}\n")
    assert main(["validate", "fold_towel.yaml", "nowhere/x.yaml", "fold_hodie"]) == 1
    lines = capsys.readouterr().out.splitlines()
    assert lines[0] == (
        "fold_towel.yaml: no tree file 'fold_towel.yaml' (did you mean 'fold_towl.yaml'?)"
    )
    assert lines[1].startswith("nowhere/x.yaml: no tree file 'nowhere/x.yaml' (there is no folder")
    assert lines[2].startswith("fold_hodie: unknown tree 'fold_hodie'; installed trees:")
    assert lines[2].endswith("(did you mean 'fold_hoodie'?)")
    assert lines[3] == "3 error(s) in 3 of 3 file(s)"
    assert ":0:0" not in "\n".join(lines)
    assert main(["validate", "fold_towl"]) == 1  # a name, with the file right here
    assert capsys.readouterr().out.splitlines()[0] == (
        "fold_towl: unknown tree 'fold_towl': installed trees are found by name, files by path"
        " (did you mean 'fold_towl.yaml'?)"
    )
    assert ":0:0" not in "\n".join(lines)


def test_show_takes_the_format_from_the_output_suffix(tmp_path, capsys):
    for suffix, start in (
        (".xml", "<?xml"),
        (".dot", "digraph"),
        (".gv", "digraph"),
        (".txt", "[ ]"),
    ):
        out = tmp_path / f"tree{suffix}"
        assert main(["show", SCRIPTED, "-o", str(out)]) == 0
        assert out.read_text().startswith(start), suffix
    explicit = tmp_path / "tree.svg"  # --style wins over the suffix
    assert main(["show", SCRIPTED, "--style", "unicode", "-o", str(explicit)]) == 0
    assert explicit.read_text().startswith("○ TA-CoT")


def test_show_writes_formats_to_files(tmp_path, capsys):
    out = tmp_path / "tree.xml"
    assert main(["show", SCRIPTED, "--style", "xml", "-o", str(out)]) == 0
    assert out.read_text().startswith(
        '<?xml version="1.0" encoding="UTF-8"?>\n<root BTCPP_format="4"'
    )
    assert main(["show", SCRIPTED]) == 0
    assert " |   `- [ ] towel? (gate)\n" in capsys.readouterr().out


def test_bad_input_is_exit_2_with_a_clean_message_never_a_traceback():
    unknown_tree = cli("show", "fold_hoodei")
    assert unknown_tree.returncode == 2
    assert "fold_hoodie" in unknown_tree.stderr  # did you mean
    assert "Traceback" not in unknown_tree.stderr
    unknown_backend = cli("run", SCRIPTED, "--backend", "mujocoo")
    assert unknown_backend.returncode == 2
    assert "unknown backend 'mujocoo'; did you mean 'mujoco'?" in unknown_backend.stderr
    assert "Traceback" not in unknown_backend.stderr
    missing_journal = cli("replay", "/nonexistent/run")
    assert missing_journal.returncode == 2 and "no journal" in missing_journal.stderr
    bad_option = cli("run", SCRIPTED, "--rate", "0", "--backend", "fake")
    assert (
        bad_option.returncode == 2
        and "a tick rate is in (0, 1000] Hz, got '0'" in bad_option.stderr
    )
    bad_flag = cli("run", SCRIPTED, "--sed", "3")
    assert bad_flag.returncode == 2 and "unrecognized arguments" in bad_flag.stderr


def test_run_exit_codes_success_and_failure(tmp_path, capsys):
    args = ["run", SCRIPTED, "--backend", "fake", "--vlm", "scripted", "--quiet"]
    assert (
        main([*args, "--run-dir", str(tmp_path / "ok"), "--set", "vlm_answers.category=towel"]) == 0
    )
    out = capsys.readouterr().out
    assert "scripted_task: SUCCESS" in out
    # what was drawn is printed before the run, with the command that repeats it
    assert f"(repeat: tracer-bt run {SCRIPTED} --seed " in out.splitlines()[0]
    # a tissue is routed to "pull out", which never moves the arm: the measure fails -> 1
    code = main([*args, "--run-dir", str(tmp_path / "no"), "--set", "vlm_answers.category=tissue"])
    out = capsys.readouterr().out
    assert code == 1
    assert "measure final_fold = 0 (threshold 0.5): FAIL" in out


def test_skills_lists_parameters(capsys):
    assert main(["skills", "fake_move"]) == 0
    out = capsys.readouterr().out
    assert "fake_move  (tracer_bt.testing.skills.MoveJoints)" in out
    assert "arm: Literal['left', 'right'] (default 'left')" in out
    assert main(["skills", "fake_mov"]) == 2


def _wait_for(path: Path, text: str, timeout: float = 20.0) -> None:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if path.exists() and text in path.read_text():
            return
        time.sleep(0.05)
    raise AssertionError(f"{text!r} never appeared in {path}")


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_signal_halts_the_tree_and_brakes_the_robot(tmp_path, sig):
    run_dir = tmp_path / "run"
    proc = subprocess.Popen(
        [sys.executable, "-m", "tracer_bt", "run", SLOW, "--backend", "fake", "--vlm", "scripted",
         "--realtime", "--run-dir", str(run_dir)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )  # fmt: skip
    journal = run_dir / "journal.jsonl"
    try:
        _wait_for(journal, '"new":"RUNNING"')  # the 3 s motion has started
        time.sleep(0.2)
        proc.send_signal(sig)
        out, err = proc.communicate(timeout=20)
    finally:
        proc.kill()
    assert proc.returncode == 130, err
    assert "INTERRUPTED" in out and "Traceback" not in err
    records = [json.loads(line) for line in journal.read_text().splitlines()]
    kinds = [r.get("event") or r["type"] for r in records]
    assert kinds.index("motion_cancelled") < kinds.index("halt") < kinds.index("robot_stopped")
    halt = next(r for r in records if r["type"] == "halt")
    assert "long move" in halt["running"]
    assert ("SIGINT" if sig == signal.SIGINT else "SIGTERM") in halt["reason"]
    cancelled = next(r for r in records if r.get("event") == "motion_cancelled")
    assert 0.0 < cancelled["progress"] < 1.0
    assert records[-1]["type"] == "summary" and records[-1]["exit_code"] == 130


def test_trees_lists_installed_trees_with_their_object(capsys):
    from tracer_bt.loader import list_trees

    assert main(["trees"]) == 0
    out = capsys.readouterr().out
    for name in list_trees():
        assert name in out
    if "fold_towel" in list_trees():
        assert "[towel]" in out


def test_replay_verb_draws_a_recorded_run(tmp_path, capsys):
    run_dir = tmp_path / "run"
    args = ["run", SLOW, "--backend", "fake", "--vlm", "none", "--perception", "none"]
    assert main([*args, "--quiet", "--run-dir", str(run_dir)]) == 0
    capsys.readouterr()
    assert main(["replay", str(run_dir), "--at", "10"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("slow_task at tick 10\n")
    assert " |- [*] long move (skill fake_move)  <<< running\n" in out
    assert main(["replay", str(run_dir / "journal.jsonl"), "--speed", "0"]) == 0
    # 3 rad at 1 rad/s: 150 spins of 20 ms, the move succeeds on tick 150 and "after" with it
    assert capsys.readouterr().out.rstrip().endswith("result: success (ok), 151 ticks")


def test_bad_input_fails_before_a_run_folder_or_backend_exists(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(["run", SCRIPTED, "--backend", "fake", "--vlm", "scriptd"]) == 2
    assert "unknown VLM 'scriptd'; did you mean 'scripted'?" in capsys.readouterr().err
    broken = tmp_path / "broken.yaml"
    broken.write_text("tree: broken\nroot: {skill: {skill: nope}}\n")
    assert main(["run", str(broken), "--backend", "fake", "--vlm", "none"]) == 2
    err = capsys.readouterr().err
    assert "unknown skill 'nope'" in err and "error: the tree failed to load (1 problem(s))" in err
    assert not (tmp_path / "runs").exists()


def test_sigterm_outside_the_tick_loop_is_an_interrupt_too(tmp_path):
    """A replay (or a simulator compiling its scene) ends with 130, not a bare kill (143)."""
    run_dir = tmp_path / "run"
    args = ["run", SLOW, "--backend", "fake", "--vlm", "none", "--perception", "none"]
    assert main([*args, "--quiet", "--run-dir", str(run_dir)]) == 0
    proc = subprocess.Popen(
        [sys.executable, "-m", "tracer_bt", "replay", str(run_dir)],  # 3 s at the run's pace
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env={**os.environ, "PYTHONUNBUFFERED": "1"},
    )
    try:
        assert proc.stdout.readline().startswith("slow_task")  # the first frame: it is playing
        time.sleep(0.3)
        proc.send_signal(signal.SIGTERM)
        out, err = proc.communicate(timeout=20)
    finally:
        proc.kill()
    assert proc.returncode == 130, err
    assert "interrupted" in err and "Traceback" not in err
    assert "result:" not in out  # it stopped before the end


def test_validate_without_files_checks_every_installed_tree_and_counts_folder_files(
    tmp_path, capsys
):
    from tracer_bt.loader import list_trees

    assert main(["validate"]) == (0 if list_trees() else 2)
    if list_trees():
        assert capsys.readouterr().out == f"ok: {len(list_trees())} file(s) valid\n"
    folder = tmp_path / "mine"
    (folder / "deeper").mkdir(parents=True)
    (folder / "a.yaml").write_text("tree: a\nroot: {check: {expr: 'true'}}\n")
    (folder / "deeper" / "b.yml").write_text("tree: b\nroot: {chek: {expr: 'true'}}\n")
    assert main(["validate", str(folder)]) == 1
    out = capsys.readouterr().out.splitlines()
    assert out[0].startswith(f"{folder / 'deeper' / 'b.yml'}:2:8: root.chek: unknown node kind")
    assert out[-1] == "1 error(s) in 1 of 2 file(s)"  # the folder's files, not "of 1"
