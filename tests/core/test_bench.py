"""The success-rate bench's bookkeeping (the runs themselves are the end-to-end tests)."""

from tracer_bt.bench import BenchRun, bench_table, object_for, summarise


def run(task, seed, passed, wall=10.0):
    return BenchRun(task, seed, "towel", "plaid", "success" if passed else "failure", passed,
                    "" if passed else "grasp lost", 0.5, 8.0, wall, 1, "runs/x")  # fmt: skip


def test_summary_counts_passes_against_the_bar():
    runs = [run("fold_towel", s, s != 3, wall=10.0 + s) for s in range(10)]
    runs += [run("fold_hoodie", s, s not in (1, 2)) for s in range(10)]
    summary = summarise(runs, bar=0.9)
    towel, hoodie = summary["fold_towel"], summary["fold_hoodie"]
    assert (towel["passed"], towel["success_rate"], towel["meets_bar"]) == (9, 0.9, True)
    assert (hoodie["passed"], hoodie["meets_bar"]) == (8, False)
    assert towel["wall_s_mean"] == 14.5 and towel["wall_s_max"] == 19.0
    assert towel["failures"] == ["seed 3 (towel): grasp lost"]
    table = bench_table(summary)
    assert "fold_towel" in table and " 90%" in table and "NO" in table


def test_tshirt_seeds_alternate_short_and_long_sleeves():
    assert [object_for("fold_tshirt", s) for s in range(3)] == [
        "short_T-shirt", "long_T-shirt", "short_T-shirt"
    ]  # fmt: skip
    assert object_for("fold_towel", 0) is None
