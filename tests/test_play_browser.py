"""``mrsynth play`` in a real browser: playwright driving Chromium (Debian's ``chromium``).

Playwright's own browser download is not used: the tests launch the system's Chromium
(``/usr/bin/chromium``, or ``$MRSYNTH_CHROMIUM``), which ``.ci/run`` installs.  Without playwright
or Chromium the tests are skipped, saying which is missing.
"""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path

import pytest

import mrsynth
from mrsynth.cli import main
from mrsynth.explanation.report import explain
from mrsynth.play.server import PlayServer
from mrsynth.play.session import Session

sync_api = pytest.importorskip("playwright.sync_api",
                               reason="playwright is not installed (pip install playwright)")

CHROMIUM = os.environ.get("MRSYNTH_CHROMIUM") or shutil.which("chromium") or "/usr/bin/chromium"
if not os.path.exists(CHROMIUM):
    pytest.skip(f"no Chromium at {CHROMIUM} (apt-get install chromium)",
                allow_module_level=True)

ROOT = Path(__file__).resolve().parent.parent
EX2 = str(ROOT / "examples" / "example2.yaml")


@pytest.fixture(scope="module")
def browser():
    pw = sync_api.sync_playwright().start()
    try:
        b = pw.chromium.launch(executable_path=CHROMIUM, args=["--no-sandbox"])
    except Exception as err:  # a Chromium that does not start: say so, once
        pw.stop()
        pytest.skip(f"Chromium at {CHROMIUM} does not start: {err}")
    yield b
    b.close()
    pw.stop()


def serve(motion):
    result = mrsynth.synthesize(EX2, motion=motion)
    session = Session(result.game, result.controller, spec=EX2)
    server = PlayServer(session, port=0, explain=(lambda: explain(result.game, simulate=False))
                        if session.counter else None)
    server.start()
    return server


@pytest.fixture(scope="module")
def interleaved():
    server = serve("interleaved")
    yield server
    server.close()


@pytest.fixture(scope="module")
def one_at_a_time():
    server = serve("one-at-a-time")
    yield server
    server.close()


@pytest.fixture
def page(browser):
    context = browser.new_context(accept_downloads=True, viewport={"width": 1360, "height": 900})
    p = context.new_page()
    yield p
    context.close()


def open_fresh(page, server):
    """Start the play again and open the page."""
    with server.lock:
        server.session.restart(server.session.state_id)
    page.goto(server.url)
    page.wait_for_selector("body[data-ready='1']")


def click(page, label):
    before = page.get_attribute("body", "data-state-id")
    page.get_by_role("button", name=label, exact=True).click()
    page.wait_for_function(f"document.body.dataset.stateId !== '{before}'")


def robot(page, name):
    g = page.locator(f"#map g.robot[data-robot='{name}']")
    return g.get_attribute("data-in"), g.get_attribute("data-heading")


def test_the_glass_sends_robot1_to_r2_and_robot2_arrives(page, interleaved):
    open_fresh(page, interleaved)
    assert "You play the environment" in page.inner_text("#subtitle")
    assert robot(page, "robot1") == ("r1", "r1")
    click(page, "robot1.glass on")
    assert robot(page, "robot1") == ("r1", "r2")  # robot1.glass' -> robot1.heading(r2)'
    assert "the controller answered: robot1 heads to r2" in page.inner_text("#last-step")
    assert "robot1.glass: on" in page.inner_text("#signals")
    assert robot(page, "robot2") == ("r6", "r5")
    click(page, "robot2 arrives in r5")
    assert robot(page, "robot2")[0] == "r5"
    assert "robot2 in r5" in page.inner_text("#legend")
    assert "G1: robot2.in(r4)" in page.inner_text("#status")
    rows = page.locator("#history tbody tr")
    assert rows.count() == 3 and "robot2 arrives in r5" in rows.nth(2).inner_text()
    click(page, "Undo")
    assert robot(page, "robot2")[0] == "r6" and rows.count() == 2


def test_an_illegal_move_shows_its_error_and_the_server_goes_on(page, interleaved):
    open_fresh(page, interleaved)
    click(page, "robot1.glass on")
    page.get_by_role("button", name="robot1 arrives in r2, robot2 arrives in r5",
                     exact=True).click()
    page.wait_for_selector("#error:not([hidden])")
    assert "at most one completion per step" in page.inner_text("#error")
    click(page, "robot1 arrives in r2")
    assert page.is_hidden("#error") and robot(page, "robot1")[0] == "r2"


def test_a_composed_move(page, interleaved):
    open_fresh(page, interleaved)
    page.click("#compose button[data-name='robot1.glass']")
    assert "→ robot1.glass on" in page.inner_text("#compose")
    click(page, "Play")
    assert robot(page, "robot1") == ("r1", "r2")
    page.select_option("#compose select[data-name='robot1.in']", "r2")
    page.select_option("#compose select[data-name='robot2.in']", "r5")
    assert "breaks at most one completion per step" in page.inner_text("#compose")
    page.click("#play-composed")
    page.wait_for_selector("#error:not([hidden])")
    assert "at most one completion per step" in page.inner_text("#error")


def test_a_stale_page_is_told_and_reloaded(page, browser, interleaved):
    open_fresh(page, interleaved)
    other = browser.new_page()
    try:
        other.goto(interleaved.url)
        other.wait_for_selector("body[data-ready='1']")
        click(page, "robot1.glass on")  # the other page's state is gone now
        other.get_by_role("button", name="nothing changes", exact=True).click()
        other.wait_for_selector("#error:not([hidden])")
        assert "is gone" in other.inner_text("#error")
        other.wait_for_function("document.body.dataset.stateId === "
                                f"'{page.get_attribute('body', 'data-state-id')}'")
    finally:
        other.close()


def test_the_graph_shows_the_neighbourhood_and_expands(page, interleaved):
    open_fresh(page, interleaved)
    nodes = page.locator("#graph .gnode")
    start = nodes.count()
    assert start == 1 + len(set(interleaved.session.node.successors))
    assert "robot1.glass on" in page.text_content("#graph")
    page.locator("#graph .gnode:not(.current)").last.click()
    page.wait_for_function(f"document.querySelectorAll('#graph .gnode').length > {start}")


def test_robot2_toward_r4_loses_to_the_counterstrategy(page, one_at_a_time):
    one_at_a_time.wait_explained(60)
    open_fresh(page, one_at_a_time)
    assert "you play the robots" in page.inner_text("#subtitle")
    click(page, "robot2 moves to r5")
    assert "robot1.glass on" in page.inner_text("#opponent")
    page.get_by_role("button", name="robot2 moves to r4", exact=True).click()
    page.wait_for_selector("#error:not([hidden])")
    assert "robot1.glass' -> robot1.heading(r2)'" in page.inner_text("#error")
    click(page, "robot1 moves to r2")
    click(page, "robot1 moves to r1")
    verdict = page.inner_text("#verdict")
    assert "The environment wins" in verdict and "robot2.in(r4)" in verdict
    assert "cannot be met" in verdict
    page.wait_for_selector("#explain li")
    text = page.inner_text("#explain")
    assert "Unrealizable core" in text and "one robot at a time" in text
    assert "Livelock" in text


def test_the_saved_events_replay_in_simulate(page, interleaved, tmp_path, capsys):
    open_fresh(page, interleaved)
    for label in ("robot1.glass on", "robot2 arrives in r5", "robot1 arrives in r2",
                  "robot2 arrives in r4", "robot1.glass off", "robot1 arrives in r1"):
        click(page, label)
    with page.expect_download() as download:
        page.click("#save-events")
    events = tmp_path / "events.yaml"
    download.value.save_as(events)
    assert "mrsynth simulate" in events.read_text()
    played = {r: [] for r in ("robot1", "robot2")}
    session = interleaved.session
    with interleaved.lock:
        path = list(session.path)
    for nid in path:
        for r in session.words.robots(session.words.values(session.controller.nodes[nid].state)):
            if not played[r["name"]] or played[r["name"]][-1] != r["in"]:
                played[r["name"]].append(r["in"])
    assert played == {"robot1": ["r1", "r2", "r1"], "robot2": ["r6", "r5", "r4"]}
    trace = tmp_path / "trace.json"
    assert main(["simulate", EX2, "--environment", str(events), "--steps", "40",
                 "--trace", str(trace)]) == 0
    capsys.readouterr()
    replayed = {r: [] for r in played}
    for step in json.loads(trace.read_text())["steps"]:
        for r in replayed:
            here = step["robots"][r]["sensed"]
            if not replayed[r] or replayed[r][-1] != here:
                replayed[r].append(here)
    for r in played:
        assert replayed[r][: len(played[r])] == played[r], r
