"""Headless Debian chromium driven by playwright (never a downloaded browser).

``open_page(url)`` loads a page, waits for the network to go idle, and returns the page with the
console errors and uncaught page errors it logged. The browser binary is ``/usr/bin/chromium``
(``apt-get install -y chromium``; ``scripts/install_browser.sh``); tests skip when it is missing
and ``CI`` is not set, and fail in CI.
"""

from __future__ import annotations

import contextlib
import functools
import http.server
import os
import shutil
import socketserver
import threading
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pytest

CHROMIUM = os.environ.get("ONROAD_CHROMIUM", "/usr/bin/chromium")
ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
        "--disable-background-networking", "--disable-component-update", "--disable-sync"]
ARTIFACTS = Path(__file__).resolve().parents[1] / "artifacts"
DOCS_IMG = Path(__file__).resolve().parents[2] / "docs" / "img"


def require_chromium() -> str:
    """The chromium path; skip the test when it is missing outside CI, fail inside CI."""
    path = CHROMIUM if Path(CHROMIUM).is_file() else shutil.which("chromium")
    if path:
        return path
    if os.environ.get("CI"):
        pytest.fail(f"{CHROMIUM} is missing in CI: run scripts/install_browser.sh "
                    "(apt-get install -y chromium)")
    pytest.skip(f"{CHROMIUM} is missing (install with scripts/install_browser.sh)")
    raise AssertionError  # unreachable


@dataclass
class Loaded:
    page: Any
    console_errors: list[str] = field(default_factory=list)
    page_errors: list[str] = field(default_factory=list)
    failed_requests: list[str] = field(default_factory=list)


@contextlib.contextmanager
def browser_page(viewport: tuple[int, int] = (1400, 1000), scale: float = 1.0) -> Iterator[Any]:
    """A fresh page of a headless chromium (closed afterwards)."""
    from playwright.sync_api import sync_playwright

    exe = require_chromium()
    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=exe, args=ARGS, headless=True)
        try:
            page = browser.new_page(viewport={"width": viewport[0], "height": viewport[1]},
                                    device_scale_factor=scale)
            yield page
        finally:
            browser.close()


def attach_listeners(page: Any) -> Loaded:
    """Record console errors, uncaught exceptions and failed requests of ``page``."""
    loaded = Loaded(page=page)
    page.on("console", lambda m: loaded.console_errors.append(m.text) if m.type == "error" else None)
    page.on("pageerror", lambda e: loaded.page_errors.append(str(e)))
    page.on("requestfailed", lambda r: loaded.failed_requests.append(r.url))
    return loaded


class _QuietHandler(http.server.SimpleHTTPRequestHandler):
    def log_message(self, *args: Any) -> None:  # noqa: D102 - keep test output clean
        pass


@contextlib.contextmanager
def serve_folder(folder: Path) -> Iterator[str]:
    """Serve ``folder`` on 127.0.0.1 (a free port) for the duration; yields the base URL."""
    handler = functools.partial(_QuietHandler, directory=str(folder))
    with socketserver.TCPServer(("127.0.0.1", 0), handler) as httpd:
        thread = threading.Thread(target=httpd.serve_forever, daemon=True)
        thread.start()
        try:
            yield f"http://127.0.0.1:{httpd.server_address[1]}"
        finally:
            httpd.shutdown()
            thread.join(timeout=5)


def screenshot(page: Any, artefact: str, docs_name: str | None = None,
               full_page: bool = True) -> Path:
    """Save a screenshot under ``tests/artifacts/<artefact>`` (kept by the test run); with
    ``docs_name`` also a small viewport-only PNG ``docs/img/<docs_name>`` for the README (the
    page is rendered at device scale 0.6 for it, so the file stays small)."""
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    path = ARTIFACTS / artefact
    page.screenshot(path=str(path), full_page=full_page)
    if docs_name:
        DOCS_IMG.mkdir(parents=True, exist_ok=True)
        page.screenshot(path=str(DOCS_IMG / docs_name), full_page=False, scale="css")
    return path
