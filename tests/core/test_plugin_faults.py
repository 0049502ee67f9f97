"""Broken and clashing plug-ins, as a user meets them: a fresh ``tracer-bt`` process whose
``sys.path`` holds real distributions (dist-info with ``entry_points.txt``) built in a tmp dir.

- a plug-in that fails to import is one warning naming its distribution; only the trees that
  use its skills fail, and their message names it;
- a plug-in that takes a name tracer-bt ships is blamed (not tracer-bt's own entry point) and
  ignored;
- a broken verb breaks only itself; a working plug-in verb is listed with its HELP and runs;
- a provider the tree never needs (the VLM of a tree with no ``ask``) is never imported.
"""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest


def make_distribution(site: Path, name: str, groups: dict[str, dict[str, str]], modules) -> None:
    """An installed distribution ``name`` in the folder ``site`` (as pip would leave it)."""
    info = site / f"{name.replace('-', '_')}-0.1.dist-info"
    info.mkdir(parents=True)
    (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {name}\nVersion: 0.1\n")
    text = "".join(
        f"[{group}]\n" + "".join(f"{k} = {v}\n" for k, v in entries.items()) + "\n"
        for group, entries in groups.items()
    )
    (info / "entry_points.txt").write_text(text)
    for module, source in modules.items():
        (site / f"{module}.py").write_text(textwrap.dedent(source))


WAVE = """
    from dataclasses import dataclass
    from tracer_bt.skill import Skill, register_skill

    @register_skill("plug_wave")
    class Wave(Skill):
        '''Wave.'''

        @dataclass
        class Params:
            times: int = 1
"""

CLASH = """
    from tracer_bt.skill import Skill, register_skill

    @register_skill("plug_first")
    class First(Skill):
        '''Registered before the clash: removed again with the plug-in.'''

    @register_skill("scripted")  # tracer_bt.testing ships a skill of this name
    class Impostor(Skill):
        '''Takes a name that is not free.'''
"""

HELLO_VERB = """
    HELP = "say hello from a plug-in"

    def add_arguments(parser):
        parser.add_argument("--name", default="world")

    def main(args):
        print(f"hello {args.name}")
        return 0
"""

TREES = {
    "plain.yaml": """
        tree: plain
        description: One scripted skill, no ask.
        root:
          skill: {name: wait, skill: scripted, params: {ticks: 2}}
    """,
    "waves.yaml": """
        tree: waves
        description: Uses the broken plug-in's skill.
        root:
          skill: {name: wave, skill: plug_wave}
    """,
    "asks.yaml": """
        tree: asks
        description: Asks, so it needs a VLM.
        blackboard:
          category: {type: str, default: null, enum: [towel, tissue]}
        root:
          sequence:
            name: main
            memory: true
            children:
              - ask: {name: ask, question: Which object?, answers: [towel, tissue], key: category}
              - skill: {name: wait, skill: scripted, params: {ticks: 1}}
    """,
}


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    """Five plug-ins: broken skills, a clash, a broken VLM, verbs good and bad, a backend clash."""
    site = tmp_path_factory.mktemp("site")
    make_distribution(
        site,
        "brokendist",
        {"tracer_bt.skills": {"waves": "plug_waves"}},
        {"plug_waves": WAVE + "    import not_a_real_module\n"},
    )
    make_distribution(
        site,
        "aaa-clash",  # its entry point `aaa` sorts before tracer-bt's `builtin` and `testing`
        {
            "tracer_bt.skills": {"aaa": "plug_clash"},
            "tracer_bt.backends": {"fake": "plug_clash:open_other"},
        },
        {"plug_clash": CLASH},
    )
    make_distribution(
        site,
        "shakydist",
        {"tracer_bt.vlms": {"shaky": "plug_shaky:ShakyVLM"}},
        {"plug_shaky": "raise ImportError('shaky needs a GPU driver')\n"},
    )
    make_distribution(
        site,
        "verbdist",
        {
            "tracer_bt.verbs": {
                "hello": "plug_hello",
                "boom": "plug_boom",
                "ghost": "plug_not_there",
                "validate": "plug_hello",
            }
        },
        {"plug_hello": HELLO_VERB, "plug_boom": "HELP = 'explodes'\n1 / 0\n"},
    )
    for name, text in TREES.items():
        (site / name).write_text(textwrap.dedent(text))
    return site


def cli(site: Path, *args: str) -> subprocess.CompletedProcess:
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(site), *sys.path])}
    return subprocess.run(
        [sys.executable, "-m", "tracer_bt", *args],
        capture_output=True,
        text=True,
        env=env,
        timeout=120,
        cwd=site,
    )


def warnings_about(stderr: str, distribution: str) -> list[str]:
    return [line for line in stderr.splitlines() if distribution in line]


def test_a_broken_plugin_warns_once_and_fails_only_the_trees_that_use_it(site):
    ok = cli(site, "validate", str(site / "plain.yaml"), str(site / "asks.yaml"))
    assert ok.returncode == 0, ok.stdout + ok.stderr
    assert ok.stdout.strip().splitlines()[-1] == "ok: 2 file(s) valid"
    warned = warnings_about(ok.stderr, "brokendist")
    assert len(warned) == 1, ok.stderr
    assert "'waves'" in warned[0] and "not_a_real_module" in warned[0]

    bad = cli(site, "validate", str(site / "waves.yaml"))
    assert bad.returncode == 1
    assert "unknown skill 'plug_wave'" in bad.stdout
    assert "plug-in(s) that failed to load: aaa-clash, brokendist" in bad.stdout


def test_a_clash_blames_the_plugin_and_keeps_tracer_bts_own(site):
    listed = cli(site, "skills", "scripted")
    assert listed.returncode == 0, listed.stderr
    assert listed.stdout.startswith("scripted  (tracer_bt.testing.skills.ScriptedSkill)")
    assert "distribution tracer-bt" in listed.stdout.splitlines()[0]
    blamed = warnings_about(listed.stderr, "aaa-clash")
    # once each: its skill, and its backend (the parser lists backends for `run --help`)
    assert len(blamed) == 2, listed.stderr
    skill_clash = next(line for line in blamed if "tracer_bt.skills" in line)
    assert "'scripted' is already registered by tracer_bt.testing.skills.ScriptedSkill" in (
        skill_clash
    )
    assert "plug-in aaa-clash" in skill_clash
    assert not any("tracer-bt (entry point" in line for line in listed.stderr.splitlines())
    # what the clashing plug-in registered before failing is gone with it
    gone = cli(site, "skills", "plug_first")
    assert gone.returncode == 2 and "unknown skill 'plug_first'" in gone.stderr


def test_a_backend_clash_keeps_tracer_bts_backend(site):
    from tracer_bt.providers import BACKENDS

    env_path = [str(site), *sys.path]
    code = (
        "from tracer_bt.providers import BACKENDS\n"
        "print(BACKENDS.targets()['fake'])\n"
        "print(BACKENDS.targets()['fake'])\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        env={**os.environ, "PYTHONPATH": os.pathsep.join(env_path)},
        timeout=60,
    )
    assert out.stdout.split() == ["tracer_bt.testing:open_fake"] * 2
    warned = warnings_about(out.stderr, "aaa-clash")
    assert len(warned) == 1 and "backend 'fake'" in warned[0], out.stderr
    assert BACKENDS.targets()["fake"] == "tracer_bt.testing:open_fake"


def test_plugin_verbs_good_broken_missing_and_clashing(site):
    helped = cli(site, "--help")
    assert helped.returncode == 0, helped.stderr
    assert "hello" in helped.stdout and "say hello from a plug-in" in helped.stdout
    assert "explodes" in helped.stdout  # listed from its source: not imported to list it
    assert "ghost" not in helped.stdout
    assert len(warnings_about(helped.stderr, "plug_not_there")) == 1
    clash = [line for line in helped.stderr.splitlines() if "'validate'" in line]
    assert len(clash) == 1 and "plug-in verbdist" in clash[0]

    hello = cli(site, "hello", "--name", "cloth")
    assert (hello.returncode, hello.stdout.strip()) == (0, "hello cloth")

    boom = cli(site, "boom")
    assert boom.returncode == 2
    assert boom.stderr.strip().splitlines()[-1] == (
        "error: verb 'boom' (module 'plug_boom', distribution verbdist) failed to import: "
        "ZeroDivisionError: division by zero"
    )
    assert "Traceback" not in boom.stderr
    still = cli(site, "validate", str(site / "plain.yaml"))  # the core's verb is untouched
    assert still.returncode == 0 and "ok: 1 file(s) valid" in still.stdout


def test_a_provider_the_tree_never_needs_is_not_loaded(site, tmp_path):
    plain = cli(
        site, "run", str(site / "plain.yaml"), "--backend", "fake", "--vlm", "shaky",
        "--quiet", "--run-dir", str(tmp_path / "plain"),
    )  # fmt: skip
    assert plain.returncode == 0, plain.stdout + plain.stderr
    assert "shaky" not in plain.stderr

    asks = cli(
        site, "run", str(site / "asks.yaml"), "--backend", "fake", "--vlm", "shaky",
        "--quiet", "--run-dir", str(tmp_path / "asks"),
    )  # fmt: skip
    assert asks.returncode == 2
    last = asks.stderr.strip().splitlines()[-1]
    assert last.startswith("error: VLM 'shaky' (from plug-in shakydist) needs module 'plug_shaky'")
    assert "shaky needs a GPU driver" in last

    typo = cli(site, "run", str(site / "plain.yaml"), "--backend", "fake", "--vlm", "shaki")
    assert typo.returncode == 2 and "unknown VLM 'shaki'; did you mean 'shaky'?" in typo.stderr
    listed = cli(site, "run", "--help")  # plug-in providers are listed, none imported
    assert "shaky" in " ".join(listed.stdout.split()) and "shaky needs" not in listed.stderr


def test_needed_reads_the_providers_each_node_declares():
    import py_trees

    from tracer_bt.providers import needed
    from tracer_bt.testing import ScriptedSkill

    skill = ScriptedSkill("s", ScriptedSkill.Params())
    root = py_trees.composites.Sequence("root", memory=True, children=[skill])
    assert needed(root) == set()

    class Looks(ScriptedSkill):
        providers = ("perception",)

    looks = Looks("l", ScriptedSkill.Params())
    wrapped = py_trees.decorators.Inverter("not", child=looks)
    assert needed(py_trees.composites.Selector("r", memory=False, children=[wrapped])) == {
        "perception"
    }
