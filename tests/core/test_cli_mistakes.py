"""Every realistic mistake ends in one clean line and exit 2, and leaves no run folder behind."""

import errno
import os
import re
import struct
import subprocess
import sys
import zlib
from pathlib import Path

import pytest

import tracer_bt.testing  # noqa: F401  (registers the test-double skills for in-process calls)
from tracer_bt.cli import build_parser, main
from tracer_bt.journal import Journal
from tracer_bt.providers import RunOptions
from tracer_bt.run_folder import RunFolderError, create_run_dir, free_run_dir

DATA = Path(__file__).parent / "data"
SCRIPTED = str(DATA / "scripted_task.yaml")
FAKE = ["--backend", "fake", "--vlm", "none", "--perception", "none", "--quiet"]
NOTASK = "tree: notask\nroot: {check: {name: ok, expr: 'true'}}\n"


@pytest.fixture(autouse=True)
def _in_tmp(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "notask.yaml").write_text(NOTASK)


def one_line_error(capsys, argv, code=2):
    """Run ``main(argv)``; its exit code is ``code`` and stderr one line with no traceback."""
    try:
        result = main(argv)
    except SystemExit as exc:  # argparse's usage errors
        result = exc.code
    err = capsys.readouterr().err
    assert result == code, err
    lines = [line for line in err.splitlines() if not line.startswith("warning: ")]
    assert len(lines) == 1 and "Traceback" not in err, err
    return lines[0]


def no_run_folders(tmp_path):
    runs = tmp_path / "runs"
    return not runs.exists() or not any(runs.iterdir())


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--seed", "-1"], "argument --seed: a seed is in 0..2**63-1, got -1"),
        (["--seed", "x"], "argument --seed: expected a whole number, got 'x'"),
        (["--rate", "inf"], "argument --rate: a tick rate is in (0, 1000] Hz, got 'inf'"),
        (["--rate", "nan"], "a tick rate is in (0, 1000] Hz, got 'nan'"),
        (["--timeout", "inf"], "argument --timeout: expected a finite number > 0, got 'inf'"),
        (["--set", "a=1", "--set", "a.b=2"], "error: --set a.b=... conflicts with --set a=1"),
        (["--set", "fake_speed=abc"], "error: --set fake_speed='abc': expected a number, got str"),
        (["--set", "fake_sped=2"], "--set fake_sped=...; did you mean 'fake_speed'?"),
        (["--run-dir", "notask.yaml"], "already exists (a file, not a folder)"),
    ],
)  # fmt: skip
def test_bad_run_options_are_one_line_exit_2(capsys, tmp_path, argv, message):
    line = one_line_error(capsys, ["run", "notask.yaml", *FAKE, *argv])
    assert message in line
    assert no_run_folders(tmp_path)


def test_a_name_that_is_a_number_is_a_located_diagnostic(capsys, tmp_path):
    (tmp_path / "named.yaml").write_text(
        "tree: named\nroot:\n  sequence:\n    name: 5\n    memory: true\n"
        "    children: [{check: {expr: 'true'}}]\n"
    )
    assert main(["run", "named.yaml", *FAKE]) == 2
    err = capsys.readouterr().err.splitlines()
    assert err == [
        "named.yaml:4:11: root.sequence.name: expected a string, got int 5",
        "error: the tree failed to load (1 problem(s))",
    ]


def test_unknown_settings_are_refused_with_the_known_ones(capsys):
    line = one_line_error(capsys, ["run", "notask.yaml", *FAKE, "--set", "nonsense=1"])
    assert line == (
        "error: unknown setting --set nonsense=... (the settings of backend 'fake': fake_speed)"
    )
    assert main(["run", "notask.yaml", *FAKE, "--set", "fake_speed=2"]) == 0  # declared: fine


def test_a_used_run_folder_is_never_reused(capsys, tmp_path):
    used = tmp_path / "used"
    assert main(["run", "notask.yaml", *FAKE, "--run-dir", str(used)]) == 0
    journal = (used / "journal.jsonl").read_text()
    line = one_line_error(capsys, ["run", "notask.yaml", *FAKE, "--run-dir", str(used)])
    assert "already exists (a folder); a run folder holds one run" in line
    assert (used / "journal.jsonl").read_text() == journal  # untouched


def test_run_folders_are_created_exclusively(tmp_path):
    first = create_run_dir(None, "t", base=tmp_path)
    second = create_run_dir(None, "t", base=tmp_path)
    assert first != second and second.name == f"{first.name}-2"
    with pytest.raises(RunFolderError, match="already exists"):
        create_run_dir(first, "t")
    blocker = tmp_path / "file"
    blocker.write_text("")
    with pytest.raises(RunFolderError, match="cannot create run folder"):
        create_run_dir(blocker / "run", "t")
    assert free_run_dir(first) == first.with_name(f"{first.name}-3")  # for bench's own names


def test_a_full_disk_is_one_line_and_leaves_no_run_folder(capsys, tmp_path, monkeypatch):
    def full(self, **fields):
        raise OSError(errno.ENOSPC, "No space left on device", str(self.path))

    monkeypatch.setattr(Journal, "header", full)
    line = one_line_error(capsys, ["run", "notask.yaml", *FAKE])
    assert "No space left on device" in line and "journal.jsonl" in line
    assert no_run_folders(tmp_path)


def test_a_backend_that_fails_to_open_leaves_no_run_folder(capsys, tmp_path):
    from tracer_bt.errors import RobotError
    from tracer_bt.providers import BACKENDS

    def unreachable(task, options):
        raise RobotError("controller 192.0.2.1 does not answer")

    BACKENDS.register("unreachable", unreachable)
    try:
        argv = ["run", "notask.yaml", *FAKE[2:], "--backend", "unreachable"]
        assert one_line_error(capsys, argv) == "error: controller 192.0.2.1 does not answer"
    finally:
        BACKENDS.unregister("unreachable")
    assert no_run_folders(tmp_path)


def test_a_tree_that_asks_with_no_vlm_is_refused_before_it_starts(capsys, tmp_path):
    assert one_line_error(capsys, ["run", "fold_towel", "--backend", "fake", "--vlm", "none"]) == (
        "error: tree 'fold_towel' uses a VLM in 19 node(s) ('ask category', 'ask tissue_pulled', "
        "'ask curtains_pulled', ...), but --vlm none gives it none; choose one of: openai, oracle, "
        "scripted, vision"
    )
    assert no_run_folders(tmp_path)


def test_a_tree_that_grounds_skills_with_no_perception_is_refused_before_it_starts(capsys):
    argv = ["run", "fold_towel", "--backend", "fake", "--perception", "none"]
    error = one_line_error(capsys, argv)
    assert error.startswith("error: tree 'fold_towel' uses a perception model in ")
    assert error.endswith("but --perception none gives it none; choose one of: model, oracle")


def test_the_repeat_hint_names_the_path_and_no_object_without_a_task(capsys):
    assert main(["run", "notask.yaml", *FAKE, "--seed", "7", "--set", "fake_speed=2"]) == 0
    first = capsys.readouterr().out.splitlines()[0]
    assert first == (
        "notask: seed 7  (repeat: tracer-bt run notask.yaml --seed 7 --backend fake "
        "--perception none --vlm none --set fake_speed=2.0)"
    )


def png_header(width, height):
    ihdr = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    crc = struct.pack(">I", zlib.crc32(b"IHDR" + ihdr))
    return b"\x89PNG\r\n\x1a\n" + struct.pack(">I", 13) + b"IHDR" + ihdr + crc


def test_texture_images_are_checked_from_their_header_before_decoding(tmp_path, monkeypatch):
    np = pytest.importorskip("numpy")
    cv2 = pytest.importorskip("cv2")
    from tracer_bt.robots.world import textures

    (tmp_path / "huge.png").write_bytes(png_header(20000, 20000))
    (tmp_path / "text.png").write_text("not an image")
    cv2.imwrite(str(tmp_path / "small.jpg"), np.zeros((40, 60, 3), np.uint8))
    assert textures.image_size(tmp_path / "small.jpg") == ("JPEG", 60, 40)
    decoded = []
    monkeypatch.setattr(cv2, "imread", lambda *a: decoded.append(a))
    rng = np.random.default_rng(0)
    with pytest.raises(
        textures.TextureError, match=r"20000 x 20000 PNG; a texture image is at most 4096"
    ):
        textures.make_texture(str(tmp_path / "huge.png"), rng)
    with pytest.raises(textures.TextureError, match="is not an image tracer-bt reads"):
        textures.texture_kind(str(tmp_path / "text.png"), rng)
    with pytest.raises(textures.TextureError, match="neither a kind nor an existing file"):
        textures.texture_kind("missing.png", rng)
    assert decoded == []  # refused from the header alone


@pytest.mark.slow
@pytest.mark.parametrize(
    ("texture", "message"),
    [("missing.png", "neither a kind nor an existing file"), ("text.png", "is not an image")],
)
def test_a_bad_texture_is_one_line_exit_2_in_a_simulated_run(capsys, tmp_path, texture, message):
    pytest.importorskip("mujoco")
    (tmp_path / "text.png").write_text("not an image")
    line = one_line_error(capsys, ["run", "fold_towel", "--texture", texture, "--quiet"])
    assert line.startswith("error: texture ") and message in line
    assert no_run_folders(tmp_path)


def test_show_refuses_suffixes_it_cannot_write(capsys, tmp_path):
    line = one_line_error(capsys, ["show", "notask.yaml", "-o", "x.pdf"])
    assert (
        line
        == "error: show -o 'x.pdf': cannot write .pdf files (suffixes: .svg, .dot, .gv, .xml, .txt)"
    )
    assert not (tmp_path / "x.pdf").exists()


def test_show_and_run_spell_the_drawing_style_the_same(capsys):
    assert main(["show", "notask.yaml", "--style", "unicode"]) == 0
    assert capsys.readouterr().out.startswith("○ ok")
    assert main(["show", "notask.yaml", "--format", "unicode"]) == 0  # the old spelling
    captured = capsys.readouterr()
    assert captured.out.startswith("○ ok") and "--format is deprecated; use --style" in captured.err
    assert main(["run", "notask.yaml", *FAKE[:-1], "--style", "unicode"]) == 0


SIM_MODULES = (
    "mujoco",
    "torch",
    "cv2",
    "ruckig",
    "pinocchio",
    "abb_robot_client",
    "imageio_ffmpeg",
)


@pytest.mark.parametrize(
    "argv",
    [["run", "fold_towel"], ["run", "fold_towel", "--backend", "abb"], ["bench", "fold_towel"],
     ["scene", "towel"]],
)  # fmt: skip
def test_a_core_only_install_says_what_to_install(argv, tmp_path):
    hide = "; ".join(f"sys.modules[{m!r}] = None" for m in SIM_MODULES)
    code = f"import sys; {hide}\nfrom tracer_bt.cli import main\nsys.exit(main(sys.argv[1:]))"
    proc = subprocess.run(
        [sys.executable, "-c", code, *argv], capture_output=True, text=True, timeout=120,
        cwd=tmp_path, env={**os.environ, "PYTHONUNBUFFERED": "1"},
    )  # fmt: skip
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in proc.stderr
    assert "pip install 'tracer-bt[sim]'" in lines[0]


SHIPPED_VERBS = ("run", "show", "validate", "trees", "skills", "replay", "schema", "import",
                 "scene", "abb-stub", "bench", "dataset", "train-affordance", "eval-affordance",
                 "eval-cot")  # fmt: skip


@pytest.mark.parametrize("verb", SHIPPED_VERBS)
def test_every_verb_help_has_an_example_and_shows_defaults(capsys, verb):
    if verb not in build_parser()._subparsers._group_actions[0].choices:
        pytest.skip(f"verb {verb!r} is not installed here")
    with pytest.raises(SystemExit) as exit_info:
        main([verb, "--help"])
    assert exit_info.value.code == 0
    out = " ".join(capsys.readouterr().out.split())  # unwrapped
    assert "examples:" in out, f"{verb} --help has no example"
    sub = build_parser([verb])._subparsers._group_actions[0].choices[verb]
    for action in sub._actions:
        if action.option_strings and action.default not in (None, False, [], "==SUPPRESS=="):
            shown = (
                "default" in (action.help or "").lower() or f"(default: {action.default})" in out
            )
            assert shown, f"{verb} {action.option_strings[0]} does not show its default"


def test_run_help_shows_its_defaults(capsys):
    with pytest.raises(SystemExit):
        main(["run", "--help"])
    out = " ".join(capsys.readouterr().out.split())
    assert "--rate RATE tick rate [Hz], at most 1000 (default: 50.0)" in out
    assert re.search(r"\(default:? mujoco\)", out) and "tree drawing (default: ascii)" in out


def test_untrusted_names_are_escaped_in_show_validate_and_run(capsys, tmp_path):
    (tmp_path / "evil.yaml").write_text(
        'tree: evil\nroot:\n  sequence:\n    name: "seq\\e[2J\\nFAKE"\n    memory: true\n'
        '    children: [{check: {name: "c\\e]0;x\\a", expr: "true"}}]\n'
    )
    assert main(["show", "evil.yaml"]) == 0
    shown = capsys.readouterr().out
    assert "\x1b" not in shown and "seq\\x1b[2J\\nFAKE" in shown and "c\\x1b]0;x\\x07" in shown
    assert main(["run", "evil.yaml", *FAKE[:-1]]) == 0  # the live view, in line mode (a pipe)
    ran = capsys.readouterr().out
    assert "\x1b" not in ran and "\x07" not in ran and "seq\\x1b[2J\\nFAKE" in ran
    assert not any(line.startswith("FAKE") for line in ran.splitlines())
    (tmp_path / "bad.yaml").write_text('tree: bad\nroot: {"\\e[31mred": {}}\n')
    assert main(["validate", "bad.yaml"]) == 1
    assert "\x1b" not in capsys.readouterr().out
    assert main(["show", "evil.yaml", "--style", "dot"]) == 0  # DOT to the terminal
    assert "\x1b" not in capsys.readouterr().out
    (tmp_path / "fails.yaml").write_text(
        'tree: fails\nroot: {check: {name: "no\\nFAKE: SUCCESS", expr: "false"}}\n'
    )
    assert main(["run", "fails.yaml", *FAKE]) == 1  # the reason in the summary names the node
    out = capsys.readouterr().out
    assert "no\\nFAKE: SUCCESS" in out and not any(
        line.startswith("FAKE") for line in out.splitlines()
    )


def test_settings_are_converted_to_their_declared_types_and_undeclared_providers_allow_any():
    from tracer_bt.providers import ProviderError
    from tracer_bt.run_settings import check_settings

    def backend(task, options): ...

    backend.SETTINGS = {"port": int, "speed": float, "host": str, "on": bool, "world": dict}
    given = {"port": 6510, "speed": 2, "host": 127, "on": True, "world": {"a": 1}}
    assert check_settings(given, [("backend 'b'", backend)]) == {
        **given,
        "speed": 2.0,
        "host": "127",
    }
    wrong = [
        ("port", 1.5, "a whole number"),
        ("port", True, "a whole number"),
        ("speed", float("inf"), "a number"),
        ("on", "yes", "true or false"),
        ("world", 3, "a group of settings"),
    ]
    for key, value, expected in wrong:
        with pytest.raises(ProviderError, match=f"--set {key}=.*: expected {expected}"):
            check_settings({key: value}, [("backend 'b'", backend)])
    plugin = lambda session: None  # noqa: E731 - declares nothing: may read any key
    assert check_settings({"anything": 1}, [("backend 'b'", backend), ("VLM 'p'", plugin)]) == {
        "anything": 1
    }


def test_a_texture_the_fake_backend_cannot_show_is_warned_about(caplog):
    from tracer_bt.testing import open_fake

    with caplog.at_level("WARNING"):
        open_fake(None, RunOptions(texture="plaid"))
    assert "the fake backend draws no scene: --texture 'plaid' has no effect" in caplog.text
