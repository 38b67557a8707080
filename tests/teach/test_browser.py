"""The teaching UI in a real browser: Debian's chromium driven by Playwright."""

import os
import re
import shutil
import socket
import threading
import time
from pathlib import Path

import pytest
import uvicorn

from dav.teach.server import create_app
from dav.teach.session import Session

CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
ARTEFACTS = Path(os.environ.get("DAV_ARTEFACTS", "test-artefacts"))

if not Path(CHROMIUM).exists():
    if os.environ.get("CI"):
        raise RuntimeError("chromium is missing: .ci/run installs it with apt-get")
    pytest.skip("chromium is not installed", allow_module_level=True)
playwright = pytest.importorskip("playwright.sync_api")


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture
def served(tmp_path):
    session = Session("msu-floor2", folder=tmp_path)
    port = free_port()
    server = uvicorn.Server(
        uvicorn.Config(
            create_app(session, port=port), host="127.0.0.1", port=port, log_level="warning"
        )
    )
    thread = threading.Thread(target=server.run, daemon=True)
    thread.start()
    deadline = time.monotonic() + 20
    while not server.started:
        assert time.monotonic() < deadline, "the server did not start"
        time.sleep(0.05)
    yield session, f"http://127.0.0.1:{port}/"
    server.should_exit = True
    thread.join(10)


@pytest.fixture
def page():
    with playwright.sync_playwright() as p:
        browser = p.chromium.launch(
            executable_path=CHROMIUM,
            headless=True,
            args=["--no-sandbox", "--disable-background-networking", "--disable-gpu"],
        )
        page = browser.new_context(viewport={"width": 1320, "height": 760}).new_page()
        errors: list[str] = []
        page.on("pageerror", lambda e: errors.append(str(e)))
        page.errors = errors
        yield page
        browser.close()


def test_a_click_in_the_laser_view_teaches_the_robot(served, page):
    session, url = served
    session.set_teacher(False)  # only the person teaches here
    page.goto(url)
    page.wait_for_function("window.davState() !== null && window.davScene() !== null")
    before = page.evaluate("window.davState().samples")
    box = page.locator("#laser").bounding_box()
    # 3 m ahead and 1 m to the left of the robot, in the page's own robot-frame mapping.
    cx, cy = page.evaluate("window.davToCanvas(3.0, 1.0)")
    page.mouse.click(box["x"] + cx, box["y"] + cy)
    page.wait_for_function("window.davState().source === 'person'", timeout=5000)
    state = page.evaluate("window.davState()")
    v, w = session.impose_point(3.0, 1.0)  # the arc of eq. 5.14 through the clicked point
    session.release()
    assert state["imposed"] == pytest.approx([v, w], abs=6e-3)  # within a pixel of the point
    assert state["command"] == pytest.approx(state["imposed"], abs=1e-4)
    assert state["samples"] > before

    page.locator("#bad").click()
    page.wait_for_function("window.davState().rewards.bad === 1", timeout=5000)
    assert session.brain.values.rewards == 1
    assert session.brain.values.q  # the punished context now has a value
    page.keyboard.press("g")
    page.wait_for_function("window.davState().rewards.good === 1", timeout=5000)

    page.keyboard.press("f")  # the top-down view follows the robot
    assert page.locator("#follow").is_checked()

    page.keyboard.press(" ")
    page.wait_for_function("window.davState().paused === true", timeout=5000)
    t = page.evaluate("window.davState().t")
    page.locator("#step").click()
    page.wait_for_function(f"window.davState().t > {t}", timeout=5000)

    ARTEFACTS.mkdir(parents=True, exist_ok=True)
    page.screenshot(path=str(ARTEFACTS / "teach.png"), full_page=True)
    assert page.errors == []


def test_one_page_teaches_at_a_time(served, page):
    session, url = served
    page.goto(url)
    page.wait_for_function("window.davState() !== null")
    page.keyboard.press("t")  # this page takes the session: the scripted teacher goes off
    page.wait_for_function("window.davState().teacher === false", timeout=5000)
    other = page.context.new_page()
    other.goto(url)
    other.wait_for_function("window.davState() !== null && window.davState().teaching")
    assert other.evaluate("window.davState().teaching") == "other"
    other.keyboard.press("t")
    other.wait_for_function(
        "document.getElementById('message').textContent.includes('another page')", timeout=5000
    )
    assert session.teacher_on is False


def test_the_speed_chosen_is_the_speed_delivered(served, page):
    session, url = served
    session.set_teacher(False)  # cheap cycles: every speed fits in a tick here
    page.goto(url)
    page.wait_for_function("window.davState() !== null && window.davState().speeds.length == 4")
    page.keyboard.press("3")  # 5x
    page.wait_for_function("window.davState().speed === 5", timeout=5000)
    # Every tick runs 5 cycles: the simulated clock moves 0.5 s from one state to the next.
    steps = page.evaluate(
        "new Promise(done => { const seen = [window.davState().t], end = performance.now() + 2e4;"
        " const look = () => { const t = window.davState().t;"
        " if (t !== seen[seen.length - 1]) seen.push(t);"
        " if (seen.length > 20 || performance.now() > end)"
        " done(seen.slice(1).map((t, i) => t - seen[i]));"
        " else requestAnimationFrame(look); }; look(); })"
    )
    assert min(steps) == pytest.approx(0.5)  # 5x, not 3x (0.3) and not 10x (1.0)
    assert all(abs(s / 0.5 - round(s / 0.5)) < 1e-6 for s in steps)  # a missed state: 1.0
    # On the wall clock, at most 5x (ticks on deadlines never burst), and the page reports what
    # is delivered: a loaded machine delivers less than asked, and says so.
    t0, w0 = page.evaluate("[window.davState().t, performance.now()]")
    page.wait_for_function(f"window.davState().t > {t0} + 10", timeout=30000)
    t1, w1 = page.evaluate("[window.davState().t, performance.now()]")
    rate = (t1 - t0) / ((w1 - w0) / 1000)
    assert rate < 6.0
    shown = re.fullmatch(r"\(delivered ([0-9.]+)x\)", page.locator("#delivered").text_content())
    assert shown and 0.6 * rate < float(shown[1]) < 6.0
    # An imposed action holds half a second of wall-clock time even at 5x (2.5 s simulated
    # when 5x is delivered); a hold of 0.5 s of simulated time would end within 0.1 s.
    page.evaluate(
        "() => { window.hold = new Promise(done => {"
        " let on = null; const end = performance.now() + 2e4;"
        " const look = () => { const s = window.davState().source;"
        " if (on === null && s === 'person') on = performance.now();"
        " if (on !== null && s !== 'person' || performance.now() > end)"
        " done(on === null ? 0 : performance.now() - on);"
        " else requestAnimationFrame(look); }; look(); }); }"
    )
    box = page.locator("#laser").bounding_box()
    cx, cy = page.evaluate("window.davToCanvas(2.0, 0.0)")
    page.mouse.click(box["x"] + cx, box["y"] + cy)
    held = page.evaluate("window.hold")
    assert held > 350  # ms: the hold's 500, less a tick (the state comes every 100 ms)


@pytest.mark.parametrize("size", [(1280, 720), (1920, 1080)])
def test_the_page_fills_the_window_and_plots_the_learning(served, page, size):
    session, url = served
    page.set_viewport_size({"width": size[0], "height": size[1]})
    page.goto(url)
    page.wait_for_function("window.davState() !== null && window.davHistory().length >= 3")

    def box(selector):
        return page.locator(selector).bounding_box()

    world, laser = box("#top"), box("#laser")
    # the world view is large, the laser view beside it, everything above the fold
    assert world["width"] > 0.45 * size[0] and world["height"] > 0.5 * size[1]
    assert laser["x"] >= world["x"] + world["width"] and laser["width"] > 300
    for selector in ("#top", "#laser", "#good", "#speed", "#message", "#plot-collisions"):
        b = box(selector)
        assert b["y"] + b["height"] <= size[1] + 1 and b["x"] + b["width"] <= size[0] + 1, selector
    # the plots draw the learning history (something other than the background)
    inked = page.evaluate(
        "(() => { const C = document.getElementById('plot-samples');"
        " const d = C.getContext('2d').getImageData(0, 0, C.width, C.height).data;"
        " let n = 0; for (let i = 0; i < d.length; i += 4) if (d[i + 2] > 150 && d[i] < 100) n++;"
        " return n; })()"
    )
    assert inked > 20  # the blue line of samples learned
    assert page.errors == []
    ARTEFACTS.mkdir(parents=True, exist_ok=True)
    page.screenshot(path=str(ARTEFACTS / f"teach-{size[0]}x{size[1]}.png"))
