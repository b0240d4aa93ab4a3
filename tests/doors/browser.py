"""Headless Chromium through selenium, and `study serve` started as its own process.

What the page shows is read from the websocket frames it receives (a script added before any
page script copies each binary frame; pyte rebuilds the screen): the terminal draws on a
canvas, so the DOM holds no text. Keys go through WebDriver's keyboard to whatever has the
focus, never to an element the test picks, so a page that does not focus its terminal fails.
"""

from __future__ import annotations

import base64
import contextlib
import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterator
from pathlib import Path

from tests.doors.sshd import REPO, free_port
from tests.doors.terminal import Screen, has_words, wait_until

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
CHROMEDRIVER = shutil.which("chromedriver")
WIDTH, HEIGHT = 1280, 800
CHROMIUM_FLAGS = (
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    f"--window-size={WIDTH},{HEIGHT}",
)

FRAME_HOOK = """
window.__doorFrames = [];
window.__doorSockets = 0;
const NativeWebSocket = window.WebSocket;
window.WebSocket = function (...args) {
  const socket = new NativeWebSocket(...args);
  window.__doorSockets += 1;
  socket.addEventListener("message", (event) => {
    if (typeof event.data === "string") { return; }
    const bytes = new Uint8Array(event.data);
    let text = "";
    for (let i = 0; i < bytes.length; i += 8192) {
      text += String.fromCharCode.apply(null, bytes.subarray(i, i + 8192));
    }
    window.__doorFrames.push(btoa(text));
  });
  return socket;
};
window.WebSocket.prototype = NativeWebSocket.prototype;
"""
"""Copies every binary frame the page receives (the app's output) for the test to read."""


def missing() -> str | None:
    """Why headless Chromium cannot run here (None: it can)."""
    if CHROMIUM is None or CHROMEDRIVER is None:
        return "Chromium and its driver (chromium, chromium-driver) are not installed"
    try:
        import selenium  # noqa: F401
    except ImportError:
        return "selenium is not installed (pip install -e '.[dev]')"
    return None


def serve_argv(folder: Path, port: int, max_participants: int) -> list[str]:
    """`wumpus-tui study serve` from this checkout."""
    return [
        sys.executable,
        "-P",
        "-m",
        "wumpus_tui",
        "study",
        "serve",
        str(folder),
        "--port",
        str(port),
        "--max-participants",
        str(max_participants),
    ]


class Served:
    """`study serve DIR` on 127.0.0.1 and a free port, as the test's child process."""

    def __init__(self, folder: Path, log: Path, max_participants: int = 8) -> None:
        self.folder = folder
        self.port = free_port()
        self.url = f"http://127.0.0.1:{self.port}/"
        self.log = log
        env = dict(os.environ, PYTHONPATH=str(REPO), OMP_NUM_THREADS="1", MKL_NUM_THREADS="1")
        self.process = subprocess.Popen(
            serve_argv(folder, self.port, max_participants),
            stdout=subprocess.DEVNULL,
            stderr=log.open("wb"),
            env=env,
        )
        deadline = time.monotonic() + 20
        while time.monotonic() < deadline and self.process.poll() is None:
            with socket.socket() as probe:
                if probe.connect_ex(("127.0.0.1", self.port)) == 0:
                    return
            time.sleep(0.05)
        self.stop()
        raise AssertionError(f"study serve did not listen:\n{log.read_text()}")

    def join_processes(self) -> list[int]:
        """The `study join` processes the server started."""
        from tests.doors.processes import processes_naming

        return [pid for pid, command in processes_naming(str(self.folder)) if " join " in command]

    def logged_pids(self, event: str) -> list[int]:
        """Process ids the server's log gives for `event` ("tab opened", "tab closed",
        "spare door started"), in order."""
        pattern = re.compile(re.escape(event) + r" \(process (\d+)")
        return [int(found) for found in pattern.findall(self.log.read_text(errors="replace"))]

    def tab_pids(self) -> set[int]:
        """The processes of the tabs open now, by the server's own account."""
        return set(self.logged_pids("tab opened")) - set(self.logged_pids("tab closed"))

    def stop(self) -> int | None:
        """SIGTERM, as systemd or Ctrl+C would; the exit code."""
        if self.process.poll() is None:
            self.process.send_signal(signal.SIGTERM)
            try:
                self.process.wait(20)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()
        return self.process.returncode


def make_driver(profile: Path):  # -> selenium.webdriver.Chrome
    """Headless Chromium with a fresh profile and a 1280x800 page."""
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    options = webdriver.ChromeOptions()
    options.binary_location = CHROMIUM
    for flag in (*CHROMIUM_FLAGS, f"--user-data-dir={profile}"):
        options.add_argument(flag)
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    return webdriver.Chrome(service=Service(CHROMEDRIVER), options=options)


class Tab:
    """One browser tab on the study's page: the screen it shows, keys typed into it."""

    def __init__(self, driver, handle: str) -> None:
        self.driver = driver
        self.handle = handle
        self.screen = Screen(200, 80)

    @classmethod
    def open(cls, driver, url: str, *, new: bool = True) -> Tab:
        """A tab (a new one unless `new` is False) with the frame hook, at `url`."""
        if new:
            driver.switch_to.new_window("tab")
        driver.execute_cdp_cmd(
            "Emulation.setDeviceMetricsOverride",
            {"width": WIDTH, "height": HEIGHT, "deviceScaleFactor": 1, "mobile": False},
        )
        driver.execute_cdp_cmd("Page.addScriptToEvaluateOnNewDocument", {"source": FRAME_HOOK})
        driver.get(url)
        return cls(driver, driver.current_window_handle)

    def focus(self) -> None:
        """Make this the tab WebDriver talks to."""
        if self.driver.current_window_handle != self.handle:
            self.driver.switch_to.window(self.handle)

    def pump(self) -> None:
        """Feed the frames that arrived to the screen."""
        self.focus()
        frames = self.driver.execute_script(
            "const f = window.__doorFrames || []; window.__doorFrames = []; return f;"
        )
        for frame in frames:
            self.screen.feed(base64.b64decode(frame))

    def wait_for(self, *words: str, timeout: float = 20.0) -> None:
        """Until every one of `words` is on the tab's screen."""
        wait_until(
            self.pump, lambda: has_words(self.screen, *words), timeout, lambda: self.screen.text
        )

    def send(self, *keys: str) -> None:
        """Type through the keyboard (to whatever the page focused)."""
        from selenium.webdriver.common.action_chains import ActionChains

        self.focus()
        ActionChains(self.driver).send_keys(*keys).perform()

    def page_text(self) -> str:
        """The page's own visible words (the busy page, the closed message)."""
        self.focus()
        return self.driver.find_element("tag name", "body").text

    def close(self) -> None:
        """Close the tab (its websocket closes with it)."""
        self.focus()
        self.driver.close()
        handles = self.driver.window_handles
        if handles:
            self.driver.switch_to.window(handles[0])


@contextlib.contextmanager
def chromium() -> Iterator[object]:
    """A driver, quit afterwards; its profile folder removed."""
    profile = Path(tempfile.mkdtemp(prefix="door-chromium-"))
    driver = make_driver(profile)
    try:
        yield driver
    finally:
        with contextlib.suppress(Exception):
            driver.quit()
        shutil.rmtree(profile, ignore_errors=True)
