"""Provider registries: lazy import by name, did-you-mean, missing modules, entry points."""

import sys

import pytest

from tracer_bt.errors import VLMError
from tracer_bt.protocols import Session, VLMQuery, World
from tracer_bt.providers import BACKENDS, VLMS, ProviderError, ProviderRegistry
from tracer_bt.testing import FakeSession, ScriptedVLM, open_fake


def test_names_resolve_lazily(tmp_path, monkeypatch):
    (tmp_path / "lazy_vlm_mod.py").write_text("class EchoVLM:\n    pass\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    registry = ProviderRegistry("VLM", "tracer_bt.vlms.none")
    registry.register("echo", "lazy_vlm_mod:EchoVLM")
    assert registry.names() == ["echo"]
    assert "lazy_vlm_mod" not in sys.modules  # nothing imported until resolve
    factory = registry.resolve("echo")
    assert factory.__name__ == "EchoVLM" and "lazy_vlm_mod" in sys.modules
    del sys.modules["lazy_vlm_mod"]
    assert set(BACKENDS.names()) >= {"mujoco", "abb", "fake"}
    assert set(VLMS.names()) >= {"oracle", "scripted"}


def test_unknown_name_suggests_and_lists_the_choices():
    with pytest.raises(ProviderError) as info:
        BACKENDS.resolve("mujocoo")
    assert "did you mean 'mujoco'?" in str(info.value)
    assert "choose from: abb, fake, mujoco" in str(info.value)


def test_missing_module_names_what_to_install():
    registry = ProviderRegistry("perception model", "tracer_bt.perception.none", "pip install big")
    registry.register("big", "not_installed_pkg.model:Net")
    with pytest.raises(ProviderError) as info:
        registry.resolve("big")
    text = str(info.value)
    assert "'not_installed_pkg.model'" in text and "pip install big" in text
    registry.register("tiny", "tracer_bt.testing:NoSuchThing")
    with pytest.raises(ProviderError, match="has no attribute 'NoSuchThing'"):
        registry.resolve("tiny")


def test_registered_callables_and_the_fake_backend_factory_contract():
    registry = ProviderRegistry("backend", "tracer_bt.backends.none")
    registry.register("mine", open_fake)
    session = registry.resolve("mine")(None, None)
    assert isinstance(session, FakeSession) and isinstance(session, Session)
    assert isinstance(session.world, World) and session.world.fact("category") == "towel"
    assert session.describe()["backend"] == "fake"
    assert session.world.measure("final_fold").passed is False
    registry.unregister("mine")
    assert "mine" not in registry.names()


def test_scripted_vlm_consumes_lists_and_rejects_answers_outside_the_query():
    vlm = ScriptedVLM({"folded": ["no", "yes"], "category": "towel"})
    ask = VLMQuery("Is it folded?", ("yes", "no"), "folded")
    assert [vlm.ask(ask).answer for _ in range(3)] == ["no", "yes", "yes"]
    assert vlm.ask(VLMQuery("?", ("bag", "towel"), "category")).answer == "towel"
    assert vlm.ask(VLMQuery("?", ("a", "b"), "unscripted")).answer == "a"
    with pytest.raises(Exception, match="not one of"):
        vlm.ask(VLMQuery("?", ("bag", "hat"), "category"))
    assert len(vlm.queries) == 6


def test_none_providers_give_no_model():
    from tracer_bt.providers import PERCEPTION

    assert PERCEPTION.resolve("none")(object()) is None
    assert VLMS.resolve("none")(object()) is None


def test_scripted_vlm_explains_yaml_booleans_and_typos():
    # `--set vlm_answers.folded='[no, yes]'` is read as YAML: [False, True]
    vlm = ScriptedVLM({"folded": [False, True], "category": "towl"})
    with pytest.raises(VLMError, match=r"answer False .*quote them"):
        vlm.ask(VLMQuery("Is it folded?", ("yes", "no"), "folded"))
    with pytest.raises(VLMError, match=r"did you mean 'towel'\?"):
        vlm.ask(VLMQuery("?", ("bag", "towel"), "category"))
