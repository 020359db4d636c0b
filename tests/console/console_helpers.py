"""Helpers shared by the console tests (imported by name: tests/ has no conftest).

``DemoProcess`` runs a real ``sdc demo`` on free ports; ``launch_chromium`` starts Debian's chromium
(never a downloaded browser) for Playwright; the page helpers know the console's element ids.
"""

from __future__ import annotations

import io
import os
import shutil
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from helpers import free_port  # noqa: F401 - the console tests import it from here

CHROMIUM = "/usr/bin/chromium"
CHROMIUM_ARGS = ["--no-sandbox", "--disable-gpu", "--enable-unsafe-swiftshader", "--disable-background-networking"]


def chromium_missing_reason() -> str | None:
    if not Path(CHROMIUM).is_file():
        return f"{CHROMIUM} is missing: apt-get install chromium (scripts/apt-packages lists it)"
    try:
        import playwright.sync_api  # noqa: F401
    except ImportError:
        return "the playwright Python package is missing (pip install -e .[dev])"
    return None


skip_without_chromium = pytest.mark.skipif(
    chromium_missing_reason() is not None and not os.environ.get("CI"), reason=chromium_missing_reason() or "")
"""Skips a browser test on a developer's machine without chromium; under CI (``CI`` set) it runs and
fails instead, so a missing install step cannot hide behind a skip."""


def launch_chromium(playwright):
    return playwright.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)


class DemoProcess:
    """``sdc demo`` as a subprocess on free ports, with its stderr collected."""

    def __init__(self, data_dir: Path, *extra: str, port: int | None = None) -> None:
        self.data_dir = Path(data_dir)
        self.port = port or free_port(pair=True)
        self.zenoh_port = free_port()
        self.lines: list[str] = []
        self.ready = threading.Event()
        cmd = [sys.executable, "-m", "sdc", "demo", "--port", str(self.port), "--zenoh-port", str(self.zenoh_port),
               "--data", str(self.data_dir), "--speech", "browser", "--no-shadows", *extra]
        self.process = subprocess.Popen(cmd, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                                        text=True, bufsize=1, start_new_session=True)
        threading.Thread(target=self._read, daemon=True).start()

    @property
    def url(self) -> str:
        return f"http://127.0.0.1:{self.port}"

    @property
    def participant_url(self) -> str:
        return f"http://127.0.0.1:{self.port + 1}"

    def _read(self) -> None:
        for line in self.process.stderr:
            self.lines.append(line.rstrip("\n"))
            if "sdc demo: ready" in line:
                self.ready.set()

    def wait_ready(self, timeout_s: float = 90.0) -> None:
        deadline = time.monotonic() + timeout_s
        while not self.ready.wait(0.2):
            if self.process.poll() is not None or time.monotonic() > deadline:
                raise AssertionError(f"sdc demo not ready (exit {self.process.poll()}):\n" + "\n".join(self.lines[-40:]))

    def kill9(self) -> None:
        self.process.send_signal(signal.SIGKILL)
        self.process.wait(10)

    def stop(self) -> int | None:
        if self.process.poll() is None:
            self.process.send_signal(signal.SIGTERM)
            try:
                self.process.wait(30)
            except subprocess.TimeoutExpired:
                os.killpg(self.process.pid, signal.SIGKILL)
                self.process.wait(10)
        return self.process.returncode

    def __enter__(self) -> "DemoProcess":
        return self

    def __exit__(self, *exc) -> None:
        self.stop()


# -- the console page ----------------------------------------------------------------------------------

class SceneRecorder:
    """What the console's viser server tells a page's 3D scene: every ``SetPositionMessage`` and
    ``SetOrientationMessage`` (node name, value) the browser receives on its websocket, decoded from
    viser 1.x's wire format (16-byte header, zstd-compressed msgpack ``{"messages": [...]}``)."""

    KINDS = {"SetPositionMessage": "position", "SetOrientationMessage": "wxyz"}

    def __init__(self) -> None:
        self.updates: list[tuple[str, str, tuple]] = []
        """(message type, node name, value) in arrival order."""
        self.undecodable = 0

    def attach(self, page) -> None:
        page.on("websocket", lambda ws: ws.on("framereceived", self._frame))

    def _frame(self, payload) -> None:
        import msgspec
        import zstandard

        if not isinstance(payload, (bytes, bytearray)) or len(payload) < 16:
            return
        size, compressed = int.from_bytes(payload[:8], "little"), int.from_bytes(payload[8:16], "little")
        try:
            inner = zstandard.ZstdDecompressor().decompress(bytes(payload[16:16 + compressed]), max_output_size=size)
            messages = msgspec.msgpack.decode(inner)["messages"]
        except Exception:  # noqa: BLE001 - counted: a test asserts it stays 0
            self.undecodable += 1
            return
        for m in messages:
            field = self.KINDS.get(m.get("type"))
            if field is not None and field in m:
                self.updates.append((m["type"], m["name"], tuple(round(float(x), 6) for x in m[field])))

    def mark(self) -> int:
        return len(self.updates)

    def values_since(self, mark: int, prefix: str) -> dict[str, set[tuple]]:
        """Distinct values each node under ``prefix`` was set to after ``mark``."""
        out: dict[str, set[tuple]] = {}
        for kind, name, value in self.updates[mark:]:
            if name.startswith(prefix):
                out.setdefault(f"{name} {self.KINDS[kind]}", set()).add(value)
        return out


def open_console(browser, url: str, scene: SceneRecorder | None = None):
    page = browser.new_page(viewport={"width": 1100, "height": 700}, accept_downloads=True)
    if scene is not None:
        scene.attach(page)
    page.goto(url)
    page.wait_for_selector("#sdc-console-display", timeout=90_000)
    return page


def tab(page, name: str) -> None:
    press(page.get_by_role("tab", name=name))


def button(page, name: str, *, exact: bool = False):
    return page.get_by_role("button", name=name, exact=exact)


def press(locator, timeout_ms: float = 60_000) -> None:
    """Click once the element is visible and enabled, without Playwright's "stable" check: with software
    WebGL under load the 3D canvas renders a few frames a second and that check alone takes seconds."""
    locator.wait_for(state="visible", timeout=timeout_ms)
    deadline = time.monotonic() + timeout_ms / 1000
    while not locator.is_enabled():
        if time.monotonic() > deadline:
            raise AssertionError(f"{locator} stayed disabled")
        time.sleep(0.1)
    locator.click(force=True, timeout=timeout_ms)


def attribute(page, selector: str, name: str, timeout_ms: float = 10_000) -> str | None:
    page.wait_for_selector(selector, state="attached", timeout=timeout_ms)
    return page.locator(selector).first.get_attribute(name)


def wait_for_attribute(page, selector: str, name: str, wanted, timeout_s: float) -> str:
    """Poll until the attribute is ``wanted`` (a value or a predicate); returns the last value."""
    deadline = time.monotonic() + timeout_s
    value = None
    while time.monotonic() < deadline:
        loc = page.locator(selector)
        value = loc.first.get_attribute(name) if loc.count() else None
        if (wanted(value) if callable(wanted) else value == wanted):
            return value
        page.wait_for_timeout(100)
    raise AssertionError(f"{selector} [{name}] is {value!r}, not {wanted!r} after {timeout_s} s")


def canvas_variance(page) -> float:
    """Pixel variance (0..255 scale, grey) of a screenshot of the 3D canvas."""
    import numpy as np
    from PIL import Image

    box = page.locator("canvas").first.bounding_box()
    assert box and box["width"] > 100 and box["height"] > 100, f"no 3D canvas on the page: {box}"
    png = page.screenshot(clip=box)
    return float(np.asarray(Image.open(io.BytesIO(png)).convert("L"), dtype=np.float64).var())


def have_espeak() -> bool:
    return shutil.which("espeak-ng") is not None


def field(page, label: str):
    """The input of the viser GUI row labelled ``label`` (viser's label ``for`` does not match the input id)."""
    return page.locator(f"xpath=//label[normalize-space()='{label}']/ancestor::div[.//input][1]//input").first
