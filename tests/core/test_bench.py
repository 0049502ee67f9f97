"""The success-rate bench: seeds, work list, table, progress lines, and whole benches on the
fake backend (the simulator's runs are in test_bench_sim.py).
"""

import io
import json
import shlex
from pathlib import Path

import pytest

from tracer_bt.bench import (
    EpisodeResult,
    Texture,
    derive_seed,
    markdown,
    object_for,
    plan,
    repeat_words,
    success_table,
    texture_of,
    thread_env,
    wilson,
)
from tracer_bt.bench.progress import Progress, duration
from tracer_bt.cli import main

DATA = Path(__file__).parent / "data"
REACH, SHORT = str(DATA / "bench_reach.yaml"), str(DATA / "bench_short.yaml")
FAKE = ["--backend", "fake", "--perception", "none", "--vlm", "none"]


def result(task, texture, episode, passed, index=0, seed=1, perception="oracle", reason=""):
    return EpisodeResult(
        index=index, task=task, texture=texture, perception=perception, vlm="oracle",
        episode=episode, seed=seed, object="towel", texture_used=texture,
        outcome="success" if passed else "failure", passed=passed,
        reason="" if passed else reason or "grasp lost", measure="final_fold", value=0.05,
        sim_time_s=20.0, wall_time_s=90.0, episode_wall_s=100.0 + episode, actions=4, ticks=1000,
        run_dir="runs/x", repeat=f"tracer-bt run {task} --seed {seed}",
    )  # fmt: skip


def test_seeds_are_pinned_and_depend_on_the_cell_and_episode_only():
    assert derive_seed(0, "fold_towel", "plaid", 0) == 2016614290  # recorded tables rerun
    assert derive_seed(7, "fold_towel", "plaid", 0) == 1043635
    seeds = {derive_seed(0, t, x, n) for t in ("a", "b") for x in ("plaid", "dots") for n in (0, 1)}
    assert len(seeds) == 8 and all(0 <= s < 2**31 for s in seeds)
    # adding a task or a provider changes no other cell's seeds; providers share scenes
    small = plan([("a", "a")], [Texture("plaid", "plaid")], [("oracle", "oracle")], 2)
    big = plan([("b", "b"), ("a", "a")], [Texture("plaid", "plaid")],
               [("oracle", "oracle"), ("model", "vision")], 2)  # fmt: skip
    seeds_of = lambda work: {(e.task, e.episode): e.seed for e in work}  # noqa: E731
    assert seeds_of(small).items() <= seeds_of(big).items()
    assert len({e.seed for e in big if e.task == "a" and e.episode == 1}) == 1


def test_work_is_episode_major_with_alternating_objects_and_own_folders(tmp_path):
    work = plan([("fold_tshirt", "fold_tshirt"), ("fold_towel", "trees/t.yaml")],
                [Texture("solid", "solid"), texture_of("cloth/mine.PNG")], [("oracle", "oracle")],
                2, runs_dir=tmp_path)  # fmt: skip
    assert [(e.episode, e.task, e.texture.family) for e in work[:4]] == [
        (0, "fold_tshirt", "solid"), (0, "fold_tshirt", "file:mine"),
        (0, "fold_towel", "solid"), (0, "fold_towel", "file:mine"),
    ]  # fmt: skip
    assert [e.index for e in work] == list(range(8))
    shirts = [e for e in work if e.task == "fold_tshirt" and e.texture.family == "solid"]
    assert [e.object for e in shirts] == ["short_T-shirt", "long_T-shirt"]
    assert [e.extra for e in shirts] == [{"object": "short_T-shirt"}, {"object": "long_T-shirt"}]
    assert object_for("fold_towel", 0) is None
    assert len({e.run_dir for e in work}) == 8
    assert work[1].run_dir == str(tmp_path / "fold_tshirt-file-mine-oracle-oracle-e000")


def test_thread_settings_default_to_one_thread_and_keep_the_callers():
    assert thread_env({}) == {"OMP_NUM_THREADS": "1"}
    given = {"OMP_NUM_THREADS": "4", "OPENBLAS_NUM_THREADS": "2", "PATH": "/bin"}
    assert thread_env(given) == {"OMP_NUM_THREADS": "4", "OPENBLAS_NUM_THREADS": "2"}


def test_texture_words_are_families_or_files():
    assert texture_of("plaid") == Texture("plaid", "plaid")
    assert texture_of("my.jpg") == Texture("file:my", "my.jpg")
    assert texture_of("dir/cloth") == Texture("file:cloth", "dir/cloth")


def test_repeat_words_name_seed_texture_providers_settings_and_timeout():
    (episode,) = plan([("fold_tshirt", "fold_tshirt")], [Texture("plaid", "plaid")],
                      [("model", "oracle")], 1, seed_base=3, timeout_s=120.0,
                      extra={"world": {"grasp": {"slip_probability": 0.2}}},
                      env={"OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "2"})  # fmt: skip
    assert shlex.join(repeat_words(episode)) == (
        "MKL_NUM_THREADS=2 OMP_NUM_THREADS=1 "
        f"tracer-bt run fold_tshirt --seed {derive_seed(3, 'fold_tshirt', 'plaid', 0)} "
        "--perception model --texture plaid --set world.grasp.slip_probability=0.2 "
        "--set object=short_T-shirt --timeout 120"
    )


def test_wilson_interval_matches_hand_computed_values():
    assert wilson(9, 10) == (0.5958, 0.9821)
    assert wilson(0, 4) == (0.0, 0.4899) and wilson(4, 4) == (0.5101, 1.0)
    assert wilson(0, 0) == (0.0, 1.0)


def test_table_counts_cells_and_rows_against_the_bar():
    runs = [
        result("fold_towel", x, n, not (x == "plaid" and n == 3), index=i, seed=100 + i)
        for i, (n, x) in enumerate((n, x) for n in range(5) for x in ("solid", "plaid"))
    ]
    runs += [result("fold_towel", "solid", n, True, index=20 + n, perception="model")
             for n in range(2)]  # fmt: skip
    table = success_table(runs, bar=0.9)
    assert table["textures"] == ["solid", "plaid"]
    plaid = next(c for c in table["cells"] if c["texture"] == "plaid")
    assert (plaid["episodes"], plaid["passed"], plaid["success_rate"]) == (5, 4, 0.8)
    assert plaid["failed"] == [{"episode": 3, "seed": 107}]
    oracle, model = table["rows"]
    assert (oracle["passed"], oracle["episodes"], oracle["meets_bar"]) == (9, 10, True)
    assert oracle["ci95"] == [0.5958, 0.9821]
    assert (model["perception"], model["passed"], model["meets_bar"]) == ("model", 2, True)
    text = markdown(table, runs)
    row = "| fold_towel | oracle | oracle | 5/5 (100 %) | 4/5 (80 %) | **9/10 (90 %)** | ok |"
    assert row in text
    assert "| fold_towel | model | oracle | 2/2 (100 %) | - | **2/2 (100 %)** | ok |" in text
    assert "episode 3 (seed 107): grasp lost" in text
    assert "`tracer-bt run fold_towel --seed 107`" in text
    assert success_table(runs, bar=0.95)["rows"][0]["meets_bar"] is False


def test_plain_progress_prints_a_line_per_episode_with_eta_and_the_repeat_of_a_failure():
    out = io.StringIO()
    progress = Progress(3, out)
    progress(result("fold_towel", "plaid", 0, True, seed=5))
    progress(result("fold_towel", "plaid", 1, False, seed=6, reason="timed out\x1b[2J"))
    lines = out.getvalue().splitlines()
    assert lines[0].startswith("[1/3] fold_towel plaid oracle+oracle e0 seed 5: pass final_fold=")
    assert "ETA " in lines[0] and lines[1].startswith("[2/3] ") and "FAIL" in lines[1]
    assert "\x1b" not in out.getvalue() and "(timed out\\x1b[2J)" in lines[1]
    assert lines[2] == "  repeat: tracer-bt run fold_towel --seed 6  (elapsed 0s, ETA 0s)"
    assert (duration(75), duration(3725), duration(5)) == ("1m15s", "1h02m", "5s")


def test_fake_bench_writes_json_markdown_png_and_its_repeats_reproduce(tmp_path, capsys):
    out = tmp_path / "b"
    args = ["bench", REACH, SHORT, *FAKE, "--episodes", "2", "--texture", "plaid", "dots",
            "--workers", "2", "--out", str(out), "--bar", "0.5"]  # fmt: skip
    assert main(args) == 1  # bench_short never passes
    data = json.loads((out / "bench.json").read_text())
    assert data["bench"]["complete"] and data["bench"]["seed_base"] == 0
    assert data["bench"]["repeat"] == shlex.join(
        ["tracer-bt", "bench", REACH, SHORT, "--episodes", "2", "--texture", "plaid", "dots",
         "--perception", "none", "--vlm", "none", "--backend", "fake", "--seed-base", "0",
         "--timeout", "240"]
    )  # fmt: skip
    rows = {r["task"]: (r["passed"], r["episodes"]) for r in data["table"]["rows"]}
    assert rows == {"bench_reach": (4, 4), "bench_short": (0, 4)}
    episodes = data["episodes"]
    assert [e["index"] for e in episodes] == list(range(8))
    short = [e for e in episodes if e["task"] == "bench_short"]
    assert {e["reason"] for e in short} == {"measure final_fold = 0.3 (threshold 0.5): FAIL"}
    assert all(e["value"] == pytest.approx(0.3) and e["sim_time_s"] == pytest.approx(0.3, abs=0.03)
               for e in short)  # fmt: skip
    for e in episodes:
        assert e["seed"] == derive_seed(0, e["task"], e["texture"], e["episode"])
        assert (Path(e["run_dir"]) / "journal.jsonl").is_file()
    assert (out / "bench.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert (
        "| bench_short | none | none | 0/2 (0 %) | 0/2 (0 %) | **0/4 (0 %)** |"
        in (out / "bench.md").read_text()
    )
    captured = capsys.readouterr()
    assert "| bench_reach | none | none | 2/2 (100 %) | 2/2 (100 %)" in captured.out
    repeat = [line.split("repeat: ")[1].split("  (elapsed")[0]
              for line in captured.out.splitlines() if "repeat: " in line]  # fmt: skip
    assert len(repeat) == 4
    words = shlex.split(repeat[0])
    env = words[: words.index("tracer-bt")]  # the threads the episode ran with
    assert env == [f"{k}={v}" for k, v in sorted(thread_env().items())] and env
    words = words[len(env) :]
    assert {int(shlex.split(r)[shlex.split(r).index("--seed") + 1]) for r in repeat} == {
        e["seed"] for e in short
    }  # in the order they finished
    assert main([*words[1:], "--run-dir", str(tmp_path / "again"), "-q"]) == 1  # same failure
    again = capsys.readouterr().out
    assert "measure final_fold = 0.3 (threshold 0.5): FAIL" in again
    # a second bench into the same folder keeps the first one's table
    assert main(["bench", REACH, *FAKE, "--episodes", "1", "--out", str(out)]) == 0
    assert json.loads((out / "bench.json").read_text()) == data
    assert (tmp_path / "b-2" / "bench.json").is_file()


def test_bad_input_stops_the_bench_with_one_line(tmp_path, capsys):
    assert main(["bench", REACH, *FAKE, "--vlm", "oracel", "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["error: unknown VLM 'oracel'; did you mean 'oracle'? (choose from: "
                   + err[0].split("(choose from: ")[1]]  # fmt: skip
    # met in a worker: a setting the fake backend does not take
    args = ["bench", REACH, *FAKE, "--episodes", "3", "--set", "fake_sped=2", "--out",
            str(tmp_path / "w")]  # fmt: skip
    assert main(args) == 2
    err = capsys.readouterr().err.strip().splitlines()[-1]
    assert err.startswith("error: bench_reach (texture drawn, perception none, vlm none): ")
    assert "fake_sped" in err and "fake_speed" in err
    assert main(["bench", REACH, *FAKE, "--texture", "nope.png", "--out", str(tmp_path)]) == 2
    assert "texture file 'nope.png' not found" in capsys.readouterr().err
    assert main(["bench", REACH, *FAKE, "--address", "x:1", "--out", str(tmp_path)]) == 2
    assert "add --executor ray" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exit_info:
        main(["bench", REACH, "--bar", "90"])
    assert exit_info.value.code == 2
    assert "a success rate is in 0..1 (0.9 = 90 %), got '90'" in capsys.readouterr().err


def test_a_terminal_gets_a_tqdm_bar_from_the_start_and_failures_on_their_own_lines():
    pytest.importorskip("tqdm")
    out = io.StringIO()
    progress = Progress(4, out, bar=True)
    assert "0/4" in out.getvalue()  # drawn before the first episode ends
    progress(result("fold_towel", "plaid", 0, False, seed=9))
    progress.close()
    text = out.getvalue()
    assert "1/4" in text and "0/1 passed" in text
    assert "  repeat: tracer-bt run fold_towel --seed 9\n" in text


def test_sigterm_halts_the_running_episode_and_writes_what_finished(tmp_path):
    import os
    import signal
    import subprocess
    import sys
    import time

    slow = tmp_path / "slow.yaml"  # 3 rad at 0.001 rad/s: 3000 s of tree time (at 0.01 an idle
    # machine finished the 300 s in the 1 s the test waits, exit 0)
    slow.write_text((DATA / "slow_task.yaml").read_text().replace("tree: slow_task", "tree: slow"))
    out = tmp_path / "b"
    args = [sys.executable, "-m", "tracer_bt", "bench", REACH, str(slow), *FAKE, "--episodes",
            "1", "--set", "fake_speed=0.001", "--timeout", "100000", "--out", str(out)]  # fmt: skip
    proc = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    lines = []
    for line in proc.stdout:  # wait for the first episode (the reach) to finish
        lines.append(line)
        if line.startswith("[1/2]"):
            break
    time.sleep(1.0)  # the slow episode is running now
    os.kill(proc.pid, signal.SIGTERM)
    out, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert (tmp_path / "b" / "bench.json").is_file(), "".join(lines) + out + err
    data = json.loads((tmp_path / "b" / "bench.json").read_text())
    assert data["bench"]["complete"] is False
    assert [e["task"] for e in data["episodes"]] == ["bench_reach"]
    journal = tmp_path / "b" / "episodes" / "slow-drawn-none-none-e000" / "journal.jsonl"
    summary = json.loads(journal.read_text().splitlines()[-1])
    assert summary["type"] == "summary" and summary["outcome"] == "interrupted"  # halted, braked
    assert "Traceback" not in err


def test_a_later_episode_that_cannot_open_is_an_error_episode_not_a_stop(tmp_path):
    from tracer_bt.bench import InputProblem, run_episode

    first, later = plan([("bench_reach", REACH)], [Texture("plaid", "plaid")], [("none", "none")],
                        2, backend="fake", extra={"fake_sped": 2}, runs_dir=tmp_path)  # fmt: skip
    problem = run_episode(first)
    assert isinstance(problem, InputProblem) and "fake_sped" in problem.message
    recorded = run_episode(later)
    assert isinstance(recorded, EpisodeResult)
    assert (recorded.outcome, recorded.passed, recorded.episode) == ("error", False, 1)
    assert "fake_sped" in recorded.reason and recorded.seed == later.seed
