"""The skill registry: decorators, entry points naming modules or classes, broken plug-ins."""

import logging
import sys
import textwrap
from dataclasses import dataclass

import pytest

import tracer_bt.registry as registry
import tracer_bt.skill as skill_module
from tracer_bt import plugins
from tracer_bt.errors import SkillError
from tracer_bt.registry import PluginError, available_skills, get_skill, load_plugins, skill_info
from tracer_bt.skill import Skill, register_skill


@pytest.fixture
def clean_registry(monkeypatch):
    """Restore the process-wide registries after the test."""
    monkeypatch.setattr(skill_module, "_REGISTRY", dict(skill_module._REGISTRY))
    monkeypatch.setattr(registry, "_LOADED", dict(registry._LOADED))
    monkeypatch.setattr(registry, "_SOURCES", dict(registry._SOURCES))
    monkeypatch.setattr(registry, "_FAILED", dict(registry._FAILED))
    monkeypatch.setattr(plugins, "_BROKEN", dict(plugins._BROKEN))  # no hint leaks to others
    before = set(sys.modules)
    yield
    for name in set(sys.modules) - before:
        if name.startswith("plug_"):
            del sys.modules[name]


def make_distribution(site, name, entry_points, modules):
    """A real installed distribution (dist-info with entry_points.txt) in a sys.path folder."""
    info = site / f"{name}-0.1.dist-info"
    info.mkdir(parents=True)
    (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {name}\nVersion: 0.1\n")
    lines = "\n".join(f"{k} = {v}" for k, v in entry_points.items())
    (info / "entry_points.txt").write_text(f"[tracer_bt.skills]\n{lines}\n")
    for module, source in modules.items():
        (site / f"{module}.py").write_text(textwrap.dedent(source))


MODULE_PLUGIN = """
    from dataclasses import dataclass
    from tracer_bt.skill import Skill, register_skill

    @register_skill("plug_wave")
    class Wave(Skill):
        '''Wave an arm a few times.

        Longer text that skill_info leaves out.
        '''

        @dataclass
        class Params:
            times: int = 2
            arm: str = "left"
"""

CLASS_PLUGIN = """
    from tracer_bt.skill import Skill

    class Nod(Skill):
        '''Nod once.'''
"""


def test_decorated_skills_are_available(clean_registry):
    @register_skill("t_reg_local")
    class Local(Skill):
        """A local skill."""

    assert available_skills()["t_reg_local"] is Local
    assert get_skill("t_reg_local") is Local


def test_a_skill_needs_a_docstring_of_its_own(clean_registry):
    """`tracer-bt skills` shows the first line; Skill's own docstring would be inherited."""
    with pytest.raises(SkillError, match=r"skill 't_reg_nodoc': Quiet needs a docstring"):

        @register_skill("t_reg_nodoc")
        class Quiet(Skill):
            pass

    assert "t_reg_nodoc" not in available_skills()


def test_entry_points_naming_a_module_or_a_class_register_their_skills(
    clean_registry, tmp_path, monkeypatch
):
    make_distribution(
        tmp_path,
        "plugdist",
        {"waves": "plug_waves", "nod": "plug_nod:Nod"},
        {"plug_waves": MODULE_PLUGIN, "plug_nod": CLASS_PLUGIN},
    )
    monkeypatch.syspath_prepend(str(tmp_path))
    loaded = load_plugins()
    assert loaded["waves"] == ("plug_wave",)
    assert loaded["nod"] == ("nod",)  # an undecorated class takes the entry point's name
    skills = available_skills()
    assert skills["plug_wave"].__module__ == "plug_waves"
    assert skills["nod"].skill_name == "nod"
    info = skill_info(skills["plug_wave"])
    assert info.doc == "Wave an arm a few times."
    assert [(p.name, p.type, p.default, p.required) for p in info.params] == [
        ("times", "int", 2, False),
        ("arm", "str", "left", False),
    ]
    assert "entry point 'waves'" in info.source and "plugdist" in info.source
    assert load_plugins() == loaded  # imported once


def test_a_broken_plugin_is_reported_by_name(clean_registry, tmp_path, monkeypatch, caplog):
    make_distribution(
        tmp_path,
        "brokendist",
        {"broken": "plug_broken"},
        {"plug_broken": "import not_a_real_module\n"},
    )
    monkeypatch.syspath_prepend(str(tmp_path))

    @register_skill("t_reg_survivor")
    class Survivor(Skill):
        """Registered beside a broken plug-in."""

    with caplog.at_level(logging.WARNING, logger="tracer_bt.plugins"):
        skills = available_skills()  # the others are still there
        available_skills()
    assert skills["t_reg_survivor"] is Survivor
    warnings = [r.getMessage() for r in caplog.records if "brokendist" in r.getMessage()]
    assert len(warnings) == 1, warnings  # once per process, not per call
    assert "'broken'" in warnings[0] and "not_a_real_module" in warnings[0]
    with pytest.raises(SkillError) as info:
        get_skill("plug_missing")
    assert "plug-in(s) that failed to load: brokendist" in str(info.value)
    with pytest.raises(PluginError) as strict:
        load_plugins(strict=True)
    assert "'broken'" in str(strict.value) and "brokendist" in str(strict.value)


def test_an_entry_point_naming_a_non_skill_is_refused(clean_registry, tmp_path, monkeypatch):
    make_distribution(tmp_path, "oddist", {"odd": "plug_odd:VALUE"}, {"plug_odd": "VALUE = 3\n"})
    monkeypatch.syspath_prepend(str(tmp_path))
    with pytest.raises(PluginError, match="expected a module or class"):
        load_plugins(strict=True)


def test_unknown_skill_suggests_the_close_name(clean_registry):
    @register_skill("t_reg_pick_place")
    class PickPlace(Skill):
        """Pick and place."""

    with pytest.raises(SkillError, match="did you mean 't_reg_pick_place'"):
        get_skill("t_reg_pick_plac")


def test_required_params_are_marked(clean_registry):
    @register_skill("t_reg_required")
    class Needs(Skill):
        """Needs an affordance."""

        @dataclass
        class Params:
            affordance: str
            speed: float = 0.5

    info = skill_info(Needs)
    assert info.params[0].required and info.params[0].default is None
    assert not info.params[1].required and info.params[1].default == 0.5


def test_parameter_docs_come_from_the_params_docstring(clean_registry):
    @register_skill("t_reg_documented")
    class Documented(Skill):
        """Fold a sleeve.

        More text that the listing leaves out.
        """

        @dataclass
        class Params:
            """Heights [m] above the table top (z = 0).

            Attributes:
                lift (float): carry height of the
                    TCP, before the place.
                arm: which arm.

            Note:
                speed: not an attribute entry (another section).
            """

            lift: float = 0.08
            arm: str = "left"
            speed: float = 1.0

    info = skill_info(Documented)
    assert info.doc == "Fold a sleeve."
    assert info.params_doc == "Heights [m] above the table top (z = 0)."
    docs = {p.name: p.doc for p in info.params}
    assert docs == {
        "lift": "carry height of the TCP, before the place.",
        "arm": "which arm.",
        "speed": "",
    }

    @register_skill("t_reg_bare")
    class Bare(Skill):
        """No parameter docs."""

        @dataclass
        class Params:
            times: int = 2

    bare = skill_info(Bare)  # the signature @dataclass writes as __doc__ is no summary
    assert bare.params_doc == "" and bare.params[0].doc == ""


def test_overriding_stop_is_refused_with_a_pointer_to_halt():
    with pytest.raises(SkillError, match="override halt"):

        class Wrong(Skill):
            def stop(self):
                pass
