"""``Skill["X.Params"]`` types ``self.params`` for a type checker and changes nothing at run time.

mypy reads a plug-in's skill the way a plug-in author's editor or CI would: the attribute types
of the nested ``Params`` dataclass come through ``self.params``; a bare ``Skill`` leaves them
``Any`` (what plug-ins written before the generic get).
"""

import textwrap
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import pytest

from tracer_bt import Skill

mypy_api = pytest.importorskip("mypy.api")

ROOT = Path(__file__).resolve().parents[2]
PLUGIN = ROOT / "examples" / "tracer_bt_example_plugin"

SNIPPET = """
from dataclasses import dataclass

from tracer_bt import Skill, register_skill
from tracer_bt_example_plugin.skills import WaveArm


@register_skill("typed_probe")
class Probe(Skill["Probe.Params"]):
    \"\"\"Probe.\"\"\"

    @dataclass
    class Params:
        speed: float = 1.0

    def start(self) -> None:
        reveal_type(self.params.speed)
        count: int = self.params.speed  # wrong on purpose: a float is not an int


class Untyped(Skill):  # type: ignore[type-arg]
    \"\"\"Untyped.\"\"\"

    def start(self) -> None:
        reveal_type(self.params)


reveal_type(WaveArm("w").params.arm)
reveal_type(WaveArm("w").params.times)
"""


@pytest.mark.slow  # a cold mypy run over the core's imports: ~20 s of CPU
def test_self_params_has_the_nested_params_types(tmp_path, monkeypatch):
    monkeypatch.setenv("MYPYPATH", f"{ROOT}:{PLUGIN}")  # the example plug-in is not installed
    probe = tmp_path / "probe.py"
    probe.write_text(textwrap.dedent(SNIPPET), encoding="utf-8")
    stdout, stderr, status = mypy_api.run(
        [
            "--strict",
            "--follow-imports=silent",
            "--no-error-summary",
            f"--cache-dir={tmp_path / 'cache'}",
            f"--config-file={ROOT / 'pyproject.toml'}",
            str(probe),
        ]
    )
    lines = [line.split(": ", 1)[1] for line in stdout.splitlines() if line.startswith(str(probe))]
    revealed = [
        line.split("Revealed type is ", 1)[1].strip('"').replace("builtins.", "")
        for line in lines
        if "Revealed type is" in line
    ]
    # Probe's speed, a bare Skill's params (Any, as before), WaveArm's arm and times.
    assert len(revealed) == 4, stdout + stderr
    speed, untyped, arm, times = revealed
    assert (speed, untyped, times) == ("float", "Any", "int"), stdout
    assert "Literal['left']" in arm and "Literal['right']" in arm, stdout
    errors = [line for line in lines if line.startswith("error:")]
    assert len(errors) == 1 and '"float", variable has type "int"' in errors[0], stdout
    assert status == 1


def test_the_type_argument_changes_nothing_at_run_time():
    class Wave(Skill["Wave.Params"]):
        """Wave."""

        @dataclass
        class Params:
            arm: Literal["left", "right"] = "left"

    assert Wave("w").params == Wave.Params()
    assert Wave("w", Wave.Params(arm="right")).params.arm == "right"
