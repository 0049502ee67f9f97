"""Prompt files (validated, located errors) and reading answers out of free text."""

import pytest
from tracer_bt.perception.vlm.answers import match_answer
from tracer_bt.perception.vlm.prompts import DEFAULT_PROMPTS, PromptError, load_prompts
from tracer_bt.perception.vlm.scenes import TOPICS

SLEEVES = ("sleeveless", "short", "long", "none")
OBJECTS = ("long_T-shirt", "short_T-shirt", "towel")


@pytest.mark.parametrize(
    ("text", "answers", "want"),
    [
        ("Yes.", ("yes", "no"), "yes"),
        ("**yes**", ("yes", "no"), "yes"),
        ("The answer is: long", SLEEVES, "long"),
        ("Final answer: short.", SLEEVES, "short"),
        ('{"answer": "no"}', ("yes", "no"), "no"),
        ("I see a long_T-shirt on the table.", OBJECTS, "long_T-shirt"),
        ("The sleeves are long.", SLEEVES, "long"),
        ("not long but short", SLEEVES, None),  # two answers: unusable, re-ask
        ("maybe", ("yes", "no"), None),
        ("", ("yes", "no"), None),
        ("T-shirt", OBJECTS, None),  # only part of two answers
    ],
)
def test_match_answer(text, answers, want):
    assert match_answer(text, answers) == want


def test_installed_prompts_cover_every_topic_and_render_the_layer_context():
    prompts = load_prompts(DEFAULT_PROMPTS, topics=TOPICS)
    assert set(prompts.questions) == set(TOPICS)
    system, user = prompts.render(
        "cuffs_at_hem",
        "Are the cuffs at the hem?",
        ("yes", "no"),
        {"layer": "attribute", "concluded": {"category": "cloth_hat", "sleeve": "long"}},
    )
    assert "robot" in system
    lines = user.splitlines()
    assert lines[0].startswith("Attribute layer")
    assert lines[1] == "Earlier layers concluded: category = cloth_hat, sleeve = long."
    assert lines[-1] == "Answer with exactly one of: yes, no."
    _, first = prompts.render(
        "category", "Which?", ("towel", "tie"), {"layer": "type", "concluded": {}}
    )
    assert "concluded" not in first and "Choose from: towel, tie." in first


def test_prompt_errors_are_located_with_did_you_mean(tmp_path):
    path = tmp_path / "p.prompts.yaml"
    path.write_text(
        "system: hi\n"
        "layers:\n"
        "  atribute: x\n"
        "questions:\n"
        "  hood_fold: y\n"
        "  sleeve: 'How long? {answer}'\n"
        "answer_fromat: z\n"
    )
    with pytest.raises(PromptError) as info:
        load_prompts(path, topics=TOPICS)
    lines = str(info.value).splitlines()
    assert lines == [
        f"{path}:3:3: layers.atribute: unknown layer kind (did you mean 'attribute'?)",
        f"{path}:5:3: questions.hood_fold: unknown topic (did you mean 'hood_folded'?)",
        f"{path}:6:11: questions.sleeve: unknown placeholder {{answer}} (did you mean 'answers'?)",
        f"{path}:7:1: answer_fromat: unknown key (did you mean 'answer_format'?)",
    ]
