"""The browser door in headless Chromium (issue 26): `study serve` with textual-serve, a
participant's code, consent and a game with arrow keys, the session file, the cap's busy
page, a screenshot of the board, and a closed tab's process ending.
"""

from __future__ import annotations

import os
import time
from pathlib import Path

from tests.doors.browser import Served, Tab
from tests.doors.conftest import DoorStudy
from tests.doors.steps import ASK_CODE, CONSENT, GAME, enter_code, play_one_game

ARROW_KEYS = {"up": "\ue013", "down": "\ue015", "right": "\ue014", "left": "\ue012"}
"""WebDriver's codes for the arrow keys (selenium's Keys.ARROW_*)."""
ENTER = "\ue007"


class Keyboard:
    """A tab as a `steps.Door`: keys through WebDriver's keyboard."""

    def __init__(self, tab: Tab) -> None:
        self.tab = tab

    def send(self, keys: str) -> None:
        self.tab.send(keys)

    def wait_for(self, *words: str, timeout: float = 20.0) -> None:
        self.tab.wait_for(*words, timeout=timeout)


def png_size(path: Path) -> tuple[int, int]:
    """Width and height from a PNG's header (and that it is one)."""
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG"
    return int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")


def test_a_participant_plays_in_the_browser(
    web_server: Served, driver, door_study: DoorStudy, tmp_path: Path
):
    """Open the page, type the code (no click: the page gives the terminal the keys), agree,
    play a game with the arrow keys: the session file holds it. A screenshot of the board is
    saved for a person to look at."""
    tab = Tab.open(driver, web_server.url)
    keys = Keyboard(tab)
    keys.wait_for(ASK_CODE, timeout=40)
    # The terminal modes the app sets once at its start reached the page (a tab given the
    # warm spare gets them replayed): the cursor hidden, bracketed paste on.
    assert tab.screen.screen.cursor.hidden
    assert (2004 << 5) in tab.screen.screen.mode  # pyte keeps private modes shifted by 5
    enter_code(keys, door_study.codes["P002"], ENTER)
    keys.wait_for(CONSENT, timeout=30)
    keys.send(ENTER)
    play_one_game(keys, ARROW_KEYS.__getitem__, finished_games=0)
    deadline = time.monotonic() + 10
    while door_study.games("P002") < 1 and time.monotonic() < deadline:
        time.sleep(0.05)
    assert door_study.games("P002") == 1
    keys.send(" ")
    keys.wait_for(f"{GAME} 2 ·")
    time.sleep(0.5)  # the page draws the frame it received
    # Kept with the test's temporary folder (pytest keeps the last three runs), or in
    # $DOORS_SCREENSHOT_DIR when set, for a person to look at.
    shot = Path(os.environ.get("DOORS_SCREENSHOT_DIR") or tmp_path) / "board.png"
    shot.parent.mkdir(parents=True, exist_ok=True)
    assert driver.save_screenshot(str(shot))
    print(f"screenshot of the board: {shot}")
    assert shot.stat().st_size > 10_000 and png_size(shot) == (1280, 800)
    size = driver.execute_script("return [window.innerWidth, window.innerHeight]")
    assert size == [1280, 800]
    font = int(driver.execute_script("return document.getElementById('terminal').dataset.fontSize"))
    assert font >= 20, "text too small for an older adult at 1280x800"
    width, height = driver.execute_script(
        "const r = document.querySelector('.xterm-screen').getBoundingClientRect();"
        "return [r.width, r.height];"
    )
    assert width >= 0.95 * 1280 and height >= 0.9 * 800, "the terminal does not fill the window"
    loaded = driver.execute_script(
        "return performance.getEntriesByType('resource').map((entry) => entry.name);"
    )
    assert loaded and all(url.startswith(web_server.url) for url in loaded), loaded
    assert not driver.get_cookies()
    assert driver.execute_script("return document.cookie") == ""
    (pid,) = web_server.tab_pids()
    tab.close()
    deadline = time.monotonic() + 15
    while (web_server.tab_pids() or pid in web_server.join_processes()) and (
        time.monotonic() < deadline
    ):
        time.sleep(0.1)
    assert pid not in web_server.join_processes(), "a closed tab's process did not end"
    assert not web_server.tab_pids()
    assert door_study.games("P002") == 1  # the finished game is kept


def test_past_the_cap_a_tab_is_told_to_come_back(web_server: Served, driver, door_study: DoorStudy):
    """With two tabs open (the cap), a third gets the busy page in plain words and starts no
    process; once a tab closes, a new one gets the door again."""
    first = Tab.open(driver, web_server.url)
    second = Tab.open(driver, web_server.url)
    first.wait_for(ASK_CODE, timeout=40)
    second.wait_for(ASK_CODE, timeout=40)
    assert len(web_server.tab_pids()) == 2
    before = set(web_server.join_processes())
    third = Tab.open(driver, web_server.url)
    words = " ".join(third.page_text().split())
    assert "try again in a minute" in words
    time.sleep(0.5)
    started = set(web_server.join_processes()) - before
    # Nothing started for the busy tab: at most the warm spare the second tab's take refilled.
    assert started <= set(web_server.logged_pids("spare door started"))
    assert len(web_server.tab_pids()) == 2
    third.close()
    first.close()
    deadline = time.monotonic() + 15
    while len(web_server.tab_pids()) > 1 and time.monotonic() < deadline:
        time.sleep(0.1)
    again = Tab.open(driver, web_server.url)
    again.wait_for(ASK_CODE, timeout=40)
    again.close()
    second.close()
