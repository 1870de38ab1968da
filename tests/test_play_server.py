"""The JSON API of ``mrsynth play``: answers, errors, concurrency, where it listens."""

from __future__ import annotations

import http.client
import json
import os
import random
import re
import subprocess
import sys
import threading
import time
from pathlib import Path

import psutil
import pytest

import mrsynth
from mrsynth.errors import OptionsConflictError
from mrsynth.play.server import ASSETS, MAX_BODY, PlayServer
from mrsynth.play.session import Session

ROOT = Path(__file__).resolve().parent.parent
EX2 = str(ROOT / "examples" / "example2.yaml")


@pytest.fixture(scope="module")
def result():
    return mrsynth.synthesize(EX2)


@pytest.fixture
def server(result):
    s = PlayServer(Session(result.game, result.controller, spec=EX2), port=0)
    s.start()
    yield s
    s.close()


def request(server, method, path, body=None, raw=None, headers=None):
    host, port = server.address
    conn = http.client.HTTPConnection(host, port, timeout=30)
    try:
        data = raw if raw is not None else (None if body is None else json.dumps(body))
        sent = {"Content-Type": "application/json"} if data is not None else {}
        sent.update(headers or {})
        conn.request(method, path, body=data, headers=sent)
        response = conn.getresponse()
        payload = response.read()
        ctype = response.getheader("Content-Type", "")
        return response.status, (json.loads(payload) if "json" in ctype else payload)
    finally:
        conn.close()


def test_the_page_and_its_assets_come_from_the_package(server):
    status, page = request(server, "GET", "/")
    assert status == 200 and b"/static/app.js" in page
    for name in ASSETS:
        status, text = request(server, "GET", f"/static/{name}")
        assert status == 200 and text
        # offline: nothing fetched from another host
        assert not re.search(rb"""(src|href)\s*=\s*["']?(https?:)?//""", text), name
        assert b"@import" not in text and b"cdn" not in text.lower(), name
    for path in ("/static/../server.py", "/static/session.py", "/etc/passwd", "/api/nothing"):
        status, body = request(server, "GET", path)
        assert status == 404 and "error" in body


def test_state_step_undo(server):
    status, state = request(server, "GET", "/api/state")
    assert status == 200 and state["step"] == 0 and state["player"] == "environment"
    glass = next(m for m in state["moves"] if m["label"] == "robot1.glass on")
    status, after = request(server, "POST", "/api/step",
                            {"state": state["state_id"], "move": glass["values"]})
    assert status == 200 and after["node"] == glass["node"] and after["step"] == 1
    assert next(r for r in after["robots"] if r["name"] == "robot1")["heading"] == "r2"
    status, back = request(server, "POST", "/api/undo", {"state": after["state_id"]})
    assert status == 200 and back["node"] == state["node"] and back["step"] == 0
    status, node = request(server, "GET", f"/api/node/{state['node']}")
    assert status == 200 and node["successors"]
    status, steps = request(server, "GET", "/api/steps")
    assert status == 200 and steps["steps"][0]["label"] == "start"


@pytest.mark.parametrize("body,status,needle", [
    ({"move": {"robot1.glass": True}}, 400, "must name the state"),
    ({"state": 1}, 400, "no \"move\""),
    ({"state": 1, "move": {"robot1.glass": "yes"}}, 400, "true or false"),
    ({"state": 1, "move": {"robot7.in": "r1"}}, 400, "unknown name"),
    ({"state": 99, "move": {"robot1.glass": True}}, 409, "is gone"),
    ([1, 2], 400, "JSON object"),
])
def test_bad_requests_get_a_json_error(server, body, status, needle):
    got, answer = request(server, "POST", "/api/step", body)
    assert got == status and needle in answer["error"]
    assert request(server, "GET", "/api/state")[0] == 200  # still up


def test_an_illegal_move_names_the_line_it_breaks(server):
    _, state = request(server, "GET", "/api/state")
    _, state = request(server, "POST", "/api/step",
                       {"state": state["state_id"], "move": {"robot1.glass": True}})
    status, answer = request(server, "POST", "/api/step", {
        "state": state["state_id"], "move": {"robot1.in": "r2", "robot2.in": "r5"}})
    assert status == 422
    assert [b["name"] for b in answer["broken"]] == ["at most one completion per step"]
    assert answer["state_id"] == state["state_id"]


def test_malformed_bodies(server):
    assert request(server, "POST", "/api/step", raw="{not json")[0] == 400
    assert request(server, "POST", "/api/step", raw=b"\xff\xfe")[0] == 400
    assert request(server, "POST", "/api/step", raw="x" * (MAX_BODY + 1))[0] == 413
    assert request(server, "POST", "/api/teleport", {"state": 1})[0] == 404
    assert request(server, "PUT", "/api/step", {"state": 1})[0] == 405
    assert request(server, "GET", "/api/state")[0] == 200


def test_only_json_posts_for_this_host_are_answered(server):
    host, port = server.address
    status, answer = request(server, "POST", "/api/undo", raw="state=1",
                             headers={"Content-Type": "application/x-www-form-urlencoded"})
    assert status == 415 and "application/json" in answer["error"]
    status, answer = request(server, "GET", "/api/state", headers={"Host": f"evil.example:{port}"})
    assert status == 403
    for name in ("127.0.0.1", "localhost"):
        assert request(server, "GET", "/api/state", headers={"Host": f"{name}:{port}"})[0] == 200


def test_200_requests_from_8_threads(server):
    """Legal moves, illegal moves and malformed requests at once: every answer is right.

    The first 96 requests are illegal or malformed only (the state never changes, so each gets
    its own error); in the other 104 legal moves race with them, and a move chosen in a state
    another thread has left is refused as stale.
    """
    _, state = request(server, "GET", "/api/state")  # both robots moving: two completions
    status, _ = request(server, "POST", "/api/step",   # at once are illegal from here on
                        {"state": state["state_id"], "move": {"robot1.glass": True}})
    assert status == 200
    answers: list[tuple[int, str, int, dict, dict]] = []
    lock = threading.Lock()
    errors: list[BaseException] = []
    halfway = threading.Barrier(8)

    def worker(seed: int) -> None:
        rng = random.Random(seed)
        try:
            for phase, count in ((1, 12), (2, 13)):
                if phase == 2:
                    halfway.wait(60)
                for _ in range(count):
                    status, state = request(server, "GET", "/api/state")
                    assert status == 200
                    legal = [m for m in state["moves"] if m["legal"]]
                    illegal = [m for m in state["moves"] if not m["legal"]]
                    pick = rng.random()
                    if phase == 2 and (pick < 0.5 or not illegal):
                        kind, move = "legal", rng.choice(legal)
                    elif pick < 0.8 and illegal:
                        kind, move = "illegal", rng.choice(illegal)
                    else:
                        kind, move = "malformed", {"values": {"robot1.glass": "maybe"}}
                    body = {"state": state["state_id"], "move": move["values"]}
                    status, answer = request(server, "POST", "/api/step", body)
                    with lock:
                        answers.append((phase, kind, status, answer,
                                        {"sent": state, "move": move}))
        except BaseException as exc:  # reported in the main thread
            errors.append(exc)

    threads = [threading.Thread(target=worker, args=(k,)) for k in range(8)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(120)
    assert not errors, errors
    assert len(answers) == 200
    done = []
    for phase, kind, status, answer, context in answers:
        sent = context["sent"]
        if status == 409:  # another thread stepped first
            assert phase == 2 and "is gone" in answer["error"]
            assert answer["state_id"] != sent["state_id"]
        elif kind == "legal":
            assert status == 200, answer
            assert answer["state_id"] == sent["state_id"] + 1
            assert answer["node"] == context["move"]["node"]
            done.append((answer["state_id"], sent["node"], answer["node"]))
        elif kind == "illegal":
            assert status == 422 and "error" in answer
            assert answer["broken"] == context["move"]["broken"]
        else:
            assert status == 400 and "true or false" in answer["error"]
    assert {(k, s) for p, k, s, _, _ in answers if p == 1} == {("illegal", 422),
                                                              ("malformed", 400)}
    assert done, "no legal move got through"
    # the successful steps, in the order of their states, are one path of the controller
    done.sort()
    nodes = server.session.controller.nodes
    for (_, a, b), (_, c, _) in zip(done, done[1:]):
        assert b in nodes[a].successors and c == b
    _, final = request(server, "GET", "/api/state")
    assert final["step"] == 1 + len(done) and final["state_id"] == 2 + len(done)


def test_port_0_is_a_free_port_on_127_0_0_1(result):
    server = PlayServer(Session(result.game, result.controller), port=0)
    try:
        host, port = server.address
        assert host == "127.0.0.1" and port > 0
        assert server.url == f"http://127.0.0.1:{port}/"
    finally:
        server.close()


def test_the_command_listens_on_127_0_0_1_only():
    env = dict(os.environ, PYTHONPATH=str(ROOT / "src") + os.pathsep + os.environ.get(
        "PYTHONPATH", ""))
    proc = subprocess.Popen([sys.executable, "-m", "mrsynth.cli", "play", EX2, "--no-browser",
                             "--port", "0"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, env=env)
    try:
        url = None
        deadline = time.monotonic() + 60
        while url is None and time.monotonic() < deadline:
            line = proc.stdout.readline()
            if not line:
                break
            match = re.search(r"on (http://127\.0\.0\.1:(\d+)/)", line)
            if match:
                url, port = match.group(1), int(match.group(2))
        assert url is not None, proc.stderr.read() if proc.poll() is not None else "no URL"
        listening = [c for c in psutil.Process(proc.pid).net_connections(kind="inet")
                     if c.status == psutil.CONN_LISTEN]
        assert [(c.laddr.ip, c.laddr.port) for c in listening] == [("127.0.0.1", port)]
        conn = http.client.HTTPConnection("127.0.0.1", port, timeout=30)
        conn.request("GET", "/api/state")
        assert conn.getresponse().status == 200
        conn.close()
    finally:
        proc.terminate()
        proc.wait(30)
        proc.stdout.close()
        proc.stderr.close()


def test_a_bad_port_is_one_line(capsys):
    from mrsynth.cli import main

    assert main(["play", EX2, "--no-browser", "--port", "70000"]) == 2
    assert "--port must be 0..65535" in capsys.readouterr().err


def test_the_command_plays_a_strategy_file(tmp_path, capsys):
    from mrsynth.cli.app import build_parser, main
    from mrsynth.cli.play import load_controller

    out = tmp_path / "ex2.json"
    assert main(["synth", EX2, "--encoding", "one-at-a-time", "-o", str(out)]) == 20
    capsys.readouterr()
    args = build_parser().parse_args(["play", EX2, str(out), "--no-browser"])
    game, controller = load_controller(args)  # the options the file records: one at a time
    assert controller.kind == "counterstrategy"
    assert Session(game, controller).player == "system"
    args = build_parser().parse_args(["play", EX2, str(out), "--encoding", "interleaved"])
    with pytest.raises(OptionsConflictError):
        load_controller(args)


def test_play_help_names_the_api(capsys):
    from mrsynth.cli import main

    with pytest.raises(SystemExit) as exit_:
        main(["play", "--help"])
    assert exit_.value.code == 0
    text = capsys.readouterr().out
    assert "--port" in text and "--host" in text and "/api/step" in text
