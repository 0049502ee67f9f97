"""--vlm openai against a real HTTP server on 127.0.0.1 that speaks the chat-completions API."""

import base64
import json
import socket
import threading
import time
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer

import cv2
import numpy as np
import pytest
from tracer_bt.perception.vlm.openai import OpenAIVLM
from tracer_bt.perception.vlm.openai_config import OpenAIConfig, Secret, load_config

from tracer_bt.errors import VLMError
from tracer_bt.protocols import VLMQuery
from tracer_bt.tacot.asking import UnusableReply, ask_checked

KEY = "sk-test-5ecret-key-0123456789"


class Server:
    """A chat-completions server; ``script`` holds one reply per request (the last repeats).

    A reply is ``(status, body, delay_s)``; a str body is sent as the message content.
    """

    def __init__(self):
        self.script, self.requests = [], []
        outer = self

        class Handler(BaseHTTPRequestHandler):
            def do_POST(self):  # noqa: N802 - http.server's name
                body = json.loads(self.rfile.read(int(self.headers["Content-Length"])))
                outer.requests.append({"path": self.path, "headers": dict(self.headers), **body})
                status, reply, delay = (
                    outer.script.pop(0) if len(outer.script) > 1 else outer.script[0]
                )
                time.sleep(delay)
                if isinstance(reply, str) and status == 200:
                    reply = {"choices": [{"message": {"role": "assistant", "content": reply}}]}
                data = reply if isinstance(reply, bytes) else json.dumps(reply).encode()
                try:
                    self.send_response(status)
                    self.send_header("Content-Type", "application/json")
                    self.send_header("Content-Length", str(len(data)))
                    self.end_headers()
                    self.wfile.write(data)
                except (BrokenPipeError, ConnectionResetError):
                    pass  # the client gave up (timeout test)

            def log_message(self, *args):
                pass

        self.httpd = ThreadingHTTPServer(("127.0.0.1", 0), Handler)
        self.url = f"http://127.0.0.1:{self.httpd.server_address[1]}/v1"
        self.thread = threading.Thread(target=self.httpd.serve_forever, args=(0.05,), daemon=True)

    def reply(self, *replies):
        self.script = [r if isinstance(r, tuple) else (200, r, 0.0) for r in replies]


@pytest.fixture
def server():
    s = Server()
    s.thread.start()
    yield s
    s.httpd.shutdown()
    s.httpd.server_close()


def vlm_for(server, **settings):
    config = OpenAIConfig(
        url=server.url,
        model="internvl2",
        api_key=Secret(KEY),
        timeout_s=settings.pop("timeout_s", 2.0),
        backoff_s=0.01,
        **settings,
    )
    return OpenAIVLM(config=config)


IMAGE = np.zeros((48, 64, 3), np.uint8)
IMAGE[10:20, 5:30] = (255, 0, 0)


def query(answers=("yes", "no"), topic="hood_folded", **context):
    return VLMQuery(
        "Is the hood folded onto the body?",
        answers,
        topic=topic,
        image=IMAGE,
        context={"layer": "structure", "concluded": {"category": "cloth_hat"}, **context},
    )


def test_good_answer_with_the_image_as_png_data_url_and_the_bearer_key(server):
    server.reply("yes")
    vlm = vlm_for(server, constrain="structured_outputs")
    answer = vlm.ask(query())
    assert (answer.answer, answer.confidence, answer.raw) == ("yes", 1.0, "yes")
    assert answer.latency_s > 0
    (req,) = server.requests
    assert req["path"] == "/v1/chat/completions" and req["model"] == "internvl2"
    assert req["headers"]["Authorization"] == f"Bearer {KEY}"
    assert req["structured_outputs"] == {"choice": ["yes", "no"]}
    system, user = req["messages"]
    assert system["role"] == "system" and "robot" in system["content"]
    text, image = user["content"]
    # TA-CoT prompting: the layer and what the earlier layers concluded are in the prompt
    assert text["text"].startswith("Structure layer")
    assert "Earlier layers concluded: category = cloth_hat." in text["text"]
    assert "Answer with exactly one of: yes, no." in text["text"]
    url = image["image_url"]["url"]
    assert url.startswith("data:image/png;base64,")
    png = np.frombuffer(base64.b64decode(url.split(",", 1)[1]), np.uint8)
    decoded = cv2.cvtColor(cv2.imdecode(png, cv2.IMREAD_COLOR), cv2.COLOR_BGR2RGB)
    assert np.array_equal(decoded, IMAGE)  # lossless, RGB order kept


@pytest.mark.parametrize(
    ("constrain", "field", "value"),
    [
        ("guided_choice", "guided_choice", ["short", "long"]),
        (
            "json_schema",
            "response_format",
            {
                "type": "json_schema",
                "json_schema": {
                    "name": "answer",
                    "schema": {
                        "type": "object",
                        "properties": {"answer": {"type": "string", "enum": ["short", "long"]}},
                        "required": ["answer"],
                        "additionalProperties": False,
                    },
                    "strict": True,
                },
            },
        ),
    ],
)
def test_constraints_by_config(server, constrain, field, value):
    server.reply('{"answer": "long"}')
    vlm = vlm_for(server, constrain=constrain)
    assert vlm.ask(query(("short", "long"), "sleeve")).answer == "long"
    assert server.requests[0][field] == value


def test_no_constraint_sends_none_and_reads_free_text(server):
    server.reply("The answer is: long. The sleeves reach the cuffs.")
    vlm = vlm_for(server, constrain="none")
    got = vlm.ask(query(("short", "long", "sleeveless"), "sleeve"))
    assert got.answer == "long" and got.confidence == 0.5
    req = server.requests[0]
    assert not {"structured_outputs", "guided_choice", "response_format"} & set(req)


def test_answer_outside_the_choices_is_re_asked_once_then_fails_quoting_it(server):
    server.reply("maybe", "perhaps later")
    vlm = vlm_for(server)
    with pytest.raises(UnusableReply, match=r"asked 2 times; last reply: .*perhaps later"):
        ask_checked(vlm, query())
    assert len(server.requests) == 2
    retry_text = server.requests[1]["messages"][1]["content"][0]["text"]
    assert 'Your previous reply was "maybe"' in retry_text


def test_a_re_ask_that_works_is_accepted(server):
    server.reply("I cannot tell", "**No.**")
    answer, attempts = ask_checked(vlm_for(server), query())
    assert answer.answer == "no"
    assert [a.answer for a in attempts] == [None, "no"]


def test_garbage_and_empty_choices_are_clear_errors(server):
    server.reply((200, b"<html>proxy error</html>", 0.0))
    with pytest.raises(VLMError, match=r"reply is not JSON: .*proxy error"):
        vlm_for(server).ask(query())
    server.reply((200, {"choices": []}, 0.0))
    with pytest.raises(VLMError, match="reply has no choices"):
        vlm_for(server).ask(query())


def test_slow_reply_past_the_timeout_is_retried_then_fails(server):
    server.reply((200, "yes", 1.0))
    vlm = vlm_for(server, timeout_s=0.2, retries=1)
    start = time.perf_counter()
    with pytest.raises(VLMError, match=r"no reply within 0.2 s \(tried 2 times\)"):
        vlm.ask(query())
    assert time.perf_counter() - start < 1.5
    assert len(server.requests) == 2


def test_http_500_is_retried_with_backoff_and_a_later_success_counts(server):
    server.reply((500, {"error": {"message": "CUDA out of memory"}}, 0.0), "yes")
    assert vlm_for(server, retries=2).ask(query()).answer == "yes"
    assert len(server.requests) == 2
    server.requests.clear()
    server.reply((500, {"error": {"message": "CUDA out of memory"}}, 0.0))
    with pytest.raises(VLMError, match=r"HTTP 500 .*CUDA out of memory \(tried 3 times\)"):
        vlm_for(server, retries=2).ask(query())


def test_vllm_image_limit_400_names_the_option_and_is_not_retried(server):
    message = "At most 1 image(s) may be provided in one request."
    server.reply((400, {"object": "error", "message": message}, 0.0))
    with pytest.raises(VLMError, match=r"HTTP 400 .*At most 1 image.*--limit-mm-per-prompt"):
        vlm_for(server, retries=3).ask(query())
    assert len(server.requests) == 1


def test_refused_connection_names_the_url():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]  # closed again: nothing listens there
    config = OpenAIConfig(url=f"http://127.0.0.1:{port}/v1", model="m", retries=1, backoff_s=0.01)
    with pytest.raises(
        VLMError, match=rf"127.0.0.1:{port}/v1/chat/completions: connection refused"
    ):
        OpenAIVLM(config=config).ask(query())


def test_query_budget(server):
    server.reply("yes")
    vlm = vlm_for(server, budget=2)
    vlm.ask(query())
    vlm.ask(query())
    with pytest.raises(VLMError, match="budget spent: 2 queries"):
        vlm.ask(query())
    assert len(server.requests) == 2


def test_key_never_in_errors_journal_or_description(server, tmp_path):
    from tracer_bt.journal import Journal, read_journal

    server.reply((401, {"error": {"message": f"invalid key {KEY}"}}, 0.0))
    vlm = vlm_for(server)
    with pytest.raises(VLMError) as info:
        vlm.ask(query())
    assert KEY not in str(info.value) and "***" in str(info.value)
    assert KEY not in repr(vlm.config) and KEY not in str(vlm.describe())
    with Journal(tmp_path / "journal.jsonl") as journal:
        journal.header(vlm=vlm.describe(), config=vlm.config)
        journal.event("vlm_failure", reason=str(info.value))
    assert KEY not in (tmp_path / "journal.jsonl").read_text()
    assert list(read_journal(tmp_path / "journal.jsonl"))[0]["vlm"]["api_key_set"] is True


def test_config_from_file_and_environment(tmp_path):
    path = tmp_path / "vlm.yaml"
    path.write_text("url: http://10.0.0.2:23333/v1\nmodel: a\nconstrain: none\ntimeout_s: 5\n")
    env = {"TRACER_VLM_MODEL": "OpenGVLab/InternVL2-2B", "TRACER_VLM_API_KEY": KEY}
    config = load_config(path, env)
    assert (config.url, config.model, config.constrain, config.timeout_s) == (
        "http://10.0.0.2:23333/v1",
        "OpenGVLab/InternVL2-2B",
        "none",
        5.0,
    )
    assert config.api_key.reveal() == KEY and KEY not in repr(config)
    path.write_text("model: a\napi_key_env: MY_KEY\n")
    assert load_config(path, {"MY_KEY": "k2"}).api_key.reveal() == "k2"


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("model: a\napi_key: sk-x\n", "must not be written in a file"),
        ("model: a\ntimout_s: 3\n", "unknown setting 'timout_s' (did you mean 'timeout_s'?)"),
        ("model: a\nconstrain: guided\n", "did you mean 'guided_choice'?"),
        ("model: a\nretries: many\n", "retries must be int, got 'many'"),
        ("url: http://x/v1\n", "no model named"),
    ],
)
def test_bad_config_is_named(tmp_path, text, message):
    path = tmp_path / "vlm.yaml"
    path.write_text(text)
    with pytest.raises(VLMError, match=str(path)) as info:
        load_config(path, {})
    assert message in str(info.value)
    assert "sk-x" not in str(info.value)
