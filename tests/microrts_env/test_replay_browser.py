"""The replay pages in a real headless Chromium (Debian's ``chromium``, driven by Playwright): they load from disk
with no console error and no network request, ``seek(t)`` shows exactly the trace's units, ``play()`` advances,
the keyboard works, the BT panel highlights the ticked nodes, a 3000-cycle episode seeks and plays without lag,
and a screenshot is written. ``REPLAY_SCREENSHOT=docs/replay.png`` also writes the README's screenshot there.

Skipped when Playwright or a Chromium binary (``$CHROMIUM``, ``chromium`` on the PATH) is missing; ``.ci/run``
installs both."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest

from tests.helpers import DATA, make_bt_run, page_payload, read_jsonl

sync_api = pytest.importorskip("playwright.sync_api", reason="needs Playwright (pip install -e '.[test]')")
CHROMIUM = os.environ.get("CHROMIUM") or shutil.which("chromium") or shutil.which("chromium-browser")
pytestmark = [
    pytest.mark.browser,
    pytest.mark.skipif(
        CHROMIUM is None, reason="no Chromium binary (apt-get install chromium, or set $CHROMIUM); .ci/run installs it"
    ),
]
# as the machine notes say: no background traffic, no first-run work, no GPU, no sandbox (root)
FLAGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]
REF = DATA / "s1_default_utt1.jsonl"


@pytest.fixture(scope="module")
def browser():
    with sync_api.sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, args=FLAGS)
        yield b
        b.close()


@pytest.fixture(scope="module")
def trace_page(tmp_path_factory):
    out = tmp_path_factory.mktemp("trace_page") / "s1.html"
    r = subprocess.run(
        [sys.executable, "-m", "microrts_env.trace", str(REF), "--html", str(out)], capture_output=True, text=True
    )
    assert r.returncode == 0, r.stderr
    return out


class Opened:
    """A page opened from disk, with what it logged and requested."""

    def __init__(self, browser, path: Path) -> None:
        self.page = browser.new_page(viewport={"width": 1240, "height": 760})
        self.errors: list[str] = []
        self.requests: list[str] = []
        self.page.on("console", lambda m: self.errors.append(m.text) if m.type in ("error", "warning") else None)
        self.page.on("pageerror", lambda e: self.errors.append(str(e)))
        self.page.on("request", lambda r: self.requests.append(r.url))
        self.url = path.resolve().as_uri()
        self.page.goto(self.url)
        self.page.wait_for_function("window.replay !== undefined")

    def js(self, expr: str, arg=None):
        return self.page.evaluate(expr, arg)

    def clean(self) -> None:
        """No console error or warning, and no request but the page itself."""
        assert self.errors == []
        assert self.requests == [self.url]


def units_of(line: dict) -> list[dict]:
    return [
        {"id": u["id"], "player": u["p"], "type": u["type"], "x": u["x"], "y": u["y"], "hp": u["hp"]}
        for u in line["units"]
    ]


def test_trace_page_seeks_plays_and_answers_keys(browser, trace_page, tmp_path):
    lines = [x for x in read_jsonl(REF) if "t" in x]
    view = Opened(browser, trace_page)
    assert view.js("window.replay.cycles") == len(lines) - 1 == 143
    for t in (0, 1, 72, 109, 110, 120, 143):
        assert view.js("t => window.replay.seek(t)", t) == t
        now = view.js("window.replay.current()")
        assert now == {"cycle": t, "units": units_of(lines[t]), "decisions": []}
    assert view.js("window.replay.seek(10**6)") == 143 and view.js("window.replay.seek(-5)") == 0
    view.page.keyboard.press("ArrowRight")
    view.page.keyboard.press("Shift+ArrowRight")
    assert view.js("window.replay.current().cycle") == 11
    view.page.keyboard.press("End")
    assert view.js("window.replay.current().cycle") == 143
    s = read_jsonl(REF)[-1]
    f_base = s["hp"][0] - s["hp"][1] + s["damage_dealt"][0] - s["damage_dealt"][1]
    assert "Blue wins" in view.page.inner_text("#scores") and f"F_base {f_base}" in view.page.inner_text("#scores")
    box = view.page.locator("#timeline").bounding_box()  # a click on the timeline's middle seeks there
    view.page.mouse.click(box["x"] + box["width"] / 2, box["y"] + box["height"] / 2)
    assert abs(view.js("window.replay.current().cycle") - 143 / 2) <= 2
    view.js("window.replay.seek(0); window.replay.speed = 200")
    view.page.keyboard.press("Space")
    view.page.wait_for_function("window.replay.current().cycle > 20", timeout=5000)
    view.page.keyboard.press("Space")
    stopped = view.js("window.replay.current().cycle")
    time.sleep(0.2)
    assert view.js("window.replay.current().cycle") == stopped and not view.js("window.replay.playing")
    assert view.page.is_hidden("#bt-panel")
    view.page.screenshot(path=str(tmp_path / "trace.png"))
    assert (tmp_path / "trace.png").stat().st_size > 1000
    view.clean()


def test_bt_page_highlights_the_ticked_nodes_and_stays_fast(browser, bt_run, tmp_path):
    _, path, best = bt_run
    data = page_payload(path.read_text())
    view = Opened(browser, path)
    n = view.js("window.replay.cycles")
    assert n == 3000 == best["length"]
    # the screenshot's moment: a cycle where the Heavy (unit 0) was ticked and an attack landed, else its first
    # tick after the first attack
    heavy = [c for c, uid, *_ in data["bt"]["ticks"] if uid == 0]
    hits = {c for c, _ in data["events"]}
    t = min([c for c in heavy if c in hits] or [c for c in heavy if c >= min(hits)])
    view.js("t => { window.replay.select(0); window.replay.seek(t); }", t)
    now = view.js("window.replay.current()")
    mine = [d for d in now["decisions"] if d["unit_id"] == 0]
    assert len(mine) == 1 and mine[0]["nodes"][0] == 0 and mine[0]["gate"]
    assert {g["outcome"] for g in mine[0]["gate"]} <= {"explore", "pass", "block", "fallback"}
    ticked = view.js("[...document.querySelectorAll('#bt-tree .node.ticked')].map(e => Number(e.dataset.node))")
    assert sorted(ticked) == sorted(mine[0]["nodes"])
    assert view.page.locator("#bt-tree .gate").count() == len(mine[0]["gate"])
    assert view.page.locator("#bt-tree .node").count() == len(data["bt"]["nodes"])
    assert "totalReward" in view.page.inner_text("#scores")
    view.page.keyboard.press("n")  # the next unit of the board, and back
    assert view.js("window.replay.selected") == 1 and "unit 1 (Ranged)" in view.page.inner_text("#bt-who")
    view.page.keyboard.press("p")
    assert view.js("window.replay.selected") == 0
    shot = tmp_path / "replay.png"
    view.page.screenshot(path=str(shot))
    assert shot.stat().st_size > 1000
    if os.environ.get("REPLAY_SCREENSHOT"):
        from PIL import Image

        Image.open(shot).convert("RGB").quantize(256).save(os.environ["REPLAY_SCREENSHOT"], optimize=True)
    # every cycle of the 3000-cycle episode, rendered in full (board, units, tree, chart): well under a frame each
    ms = view.js(
        "() => { const t0 = performance.now(); for (let t = 0; t <= window.replay.cycles; t++) "
        "window.replay.seek(t); return (performance.now() - t0) / (window.replay.cycles + 1); }"
    )
    print(f"\n3000-cycle page: {path.stat().st_size / 1024:.0f} KiB, {ms:.2f} ms per seek")
    assert ms < 16
    # playing at 500 cycles/s keeps up: about a second of play covers most of the 500 cycles
    view.js("window.replay.seek(0); window.replay.speed = 500; window.replay.play()")
    time.sleep(1.0)
    played = view.js("window.replay.current().cycle")
    view.js("window.replay.pause()")
    print(f"500 cycles/s for 1 s reached cycle {played}")
    assert played > 250
    view.clean()


def test_learned_gate_chips_show_the_value_and_the_threshold(browser, tmp_path):
    """A DQN gate's run: ``current().decisions[].gate`` entries say their kind and carry the nominated key's
    Q-value and the threshold, and the chips print them."""
    _, path, _ = make_bt_run(tmp_path, "Selector2(Sequence2(CFE, ACE), ACB)", ["rl.kind=dqn"])
    data = page_payload(path.read_text())
    t, uid = next((c, u) for c, u, _, gate in data["bt"]["ticks"] if gate)
    view = Opened(browser, path)
    view.js("([t, uid]) => { window.replay.select(uid); window.replay.seek(t); }", [t, uid])
    mine = [d for d in view.js("window.replay.current()")["decisions"] if d["unit_id"] == uid]
    gates = mine[0]["gate"]
    assert gates and all(g["kind"] == "dqn" and isinstance(g["q_sel"], float | int) and "theta" in g for g in gates)
    chips = view.page.locator("#bt-tree .gate").all_inner_texts()
    assert len(chips) == len(gates) and all(
        f" Q {g['q_sel']:.3f} theta {g['theta']:.3f}" in c for c, g in zip(chips, gates, strict=True)
    )
    assert "(DQN gate on)" in view.page.inner_text("#bt-string")
    view.clean()
