"""Writes docs/teach.png: the teaching page after a few minutes of the default session.

.venv/bin/python tools/teach_screenshot.py [--cycles 2500] [--out docs/teach.png]
"""

from __future__ import annotations

import argparse
import tempfile
import threading
import time

import uvicorn
from playwright.sync_api import sync_playwright

from dav.teach.server import create_app
from dav.teach.session import Session


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--cycles", type=int, default=2500)
    ap.add_argument("--out", default="docs/teach.png")
    ap.add_argument("--port", type=int, default=8766)
    args = ap.parse_args()
    session = Session("msu-floor2", folder=tempfile.mkdtemp())
    for _ in range(args.cycles):  # the scripted teacher at work, faster than real time
        session.cycle()
    server = uvicorn.Server(
        uvicorn.Config(create_app(session, port=args.port), port=args.port, log_level="error")
    )
    threading.Thread(target=server.run, daemon=True).start()
    while not server.started:
        time.sleep(0.05)
    with sync_playwright() as p:
        browser = p.chromium.launch(
            executable_path="/usr/bin/chromium", headless=True, args=["--no-sandbox"]
        )
        page = browser.new_context(viewport={"width": 1440, "height": 810}).new_page()
        page.goto(f"http://127.0.0.1:{args.port}/")
        page.wait_for_function("window.davState() !== null")
        time.sleep(1.5)
        page.screenshot(path=args.out, full_page=True)
        browser.close()
    server.should_exit = True
    print(args.out)


if __name__ == "__main__":
    main()
