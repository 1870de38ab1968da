"""Screenshots of ``mrsynth play`` in both modes, for the README's tour.

Example 2 interleaved (realizable: the user plays the environment) after the glass sensor turns
on and robot 2 arrives in r5, and Example 2 one robot at a time (unrealizable: the user plays the
robots) once the counterstrategy has won.  The page is driven in Chromium through playwright
(``pip install playwright``; Debian's ``chromium``, or ``--chromium PATH``).

Run from the repository's root: ``python experiments/play_screenshots.py`` (writes
``docs/play_controller.png`` and ``docs/play_counterstrategy.png``; ``--out DIR`` elsewhere).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import mrsynth
from mrsynth.explanation.report import explain
from mrsynth.play.server import PlayServer
from mrsynth.play.session import Session

ROOT = Path(__file__).resolve().parent.parent
SPEC = "examples/example2.yaml"


def serve(motion: str) -> PlayServer:
    """A server of Example 2 under ``motion`` on a free port, its explanation computed."""
    result = mrsynth.synthesize(ROOT / SPEC, motion=motion)
    session = Session(result.game, result.controller, spec=SPEC)
    server = PlayServer(session, port=0, explain=(lambda: explain(result.game, simulate=False))
                        if session.counter else None)
    server.start()
    server.wait_explained()
    return server


def click(page, label: str) -> None:
    """Click the move button ``label`` and wait for the page to take the step."""
    before = page.get_attribute("body", "data-state-id")
    page.get_by_role("button", name=label, exact=True).click()
    page.wait_for_function(f"document.body.dataset.stateId !== '{before}'")


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--out", type=Path, default=ROOT / "docs")
    parser.add_argument("--chromium", default="/usr/bin/chromium")
    args = parser.parse_args(argv)
    from playwright.sync_api import sync_playwright

    args.out.mkdir(parents=True, exist_ok=True)
    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=args.chromium, args=["--no-sandbox"])
        page = browser.new_page(viewport={"width": 1360, "height": 900}, device_scale_factor=1)
        for motion, moves, name in (
                ("interleaved", ["robot1.glass on", "robot2 arrives in r5"], "play_controller"),
                ("one-at-a-time", ["robot2 moves to r5", "robot1 moves to r2",
                                   "robot1 moves to r1"], "play_counterstrategy")):
            server = serve(motion)
            try:
                page.goto(server.url)
                page.wait_for_selector("body[data-ready='1']")
                for label in moves:
                    click(page, label)
                if name == "play_controller":  # show one node expanded in the graph
                    page.locator("#graph .gnode:not(.current)").first.click()
                    page.wait_for_timeout(300)
                path = args.out / f"{name}.png"
                page.screenshot(path=str(path), full_page=True)
                print(f"{path.relative_to(ROOT) if path.is_relative_to(ROOT) else path}")
            finally:
                server.close()
        browser.close()


if __name__ == "__main__":
    main()
