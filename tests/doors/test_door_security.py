"""The doors' security promises (issue 26), tested against the real sshd and `study serve`:
a wrong code says nothing about who exists, the wrong-code limit is shared by every door,
nothing typed reaches a shell, no cookie, no file outside the page's own, and a hostile
participant (a 1 MB paste, 1,000 keys a second, a tab opened and closed 100 times) stops
neither the server nor another participant's game.
"""

from __future__ import annotations

import http.client
import json
import sys
import tempfile
import time
from collections.abc import Iterator
from pathlib import Path

import pytest
from websockets.exceptions import InvalidStatus

from engine.study.attempts import ATTEMPTS_NAME
from tests.doors import browser
from tests.doors.conftest import DoorStudy
from tests.doors.sshd import Sshd
from tests.doors.steps import ASK_CODE, CONSENT, GAME, WRONG, enter_code, try_wrong_code
from tests.doors.terminal import ARROWS, ENTER
from tests.doors.ws_tab import WsTab


@pytest.fixture(scope="module")
def served(door_study: DoorStudy) -> Iterator[browser.Served]:
    """`study serve` of this module's study, three tabs at most; stopped at the end (SIGTERM)
    with tabs still open: it exits 0 and no tab's process outlives it."""
    reason = browser.missing()
    if reason:
        pytest.skip(reason)
    with tempfile.TemporaryDirectory(prefix="door-serve-") as work:
        server = browser.Served(door_study.folder, Path(work) / "serve.log", max_participants=3)
        try:
            yield server
        finally:
            assert server.stop() == 0
            assert not server.join_processes(), "a tab's process outlived the server"


def failures(study: DoorStudy) -> int:
    """Wrong codes counted in the study folder (the count every door shares)."""
    path = study.folder / "attempts.json"
    if not path.exists():
        return 0
    return len(json.loads(path.read_text(encoding="utf-8"))["failures"])


def near_miss(code: str) -> str:
    """`code` with its last character changed (a typing slip of a real participant's code)."""
    last = code[-1]
    return code[:-1] + ("A" if last != "A" else "B")


def test_a_wrong_code_says_nothing_about_who_exists(served, door_study: DoorStudy):
    """A made-up code and a real code one character off get the very same screen."""
    tab = WsTab(served.port)
    try:
        screens = []
        for typed in ("ZZZZ-ZZZZ", near_miss(door_study.codes["P003"])):
            counted = failures(door_study)
            assert try_wrong_code(tab, typed, ENTER) == "wrong"
            assert failures(door_study) == counted + 1
            time.sleep(0.3)  # the screen settles
            tab.pump()
            screens.append(tab.screen.text)
        assert screens[0] == screens[1]
        assert WRONG in " ".join(screens[0].split())
    finally:
        tab.close()


def test_the_wrong_code_limit_holds_across_tabs_and_ssh(
    served, ssh_server: Sshd, door_study: DoorStudy
):
    """Wrong codes over SSH count for the browser too: once five failures are counted in
    all, a tab's quick next tries are made to wait, though the tab itself failed fewer than
    five times."""
    login = ssh_server.login()
    tab = WsTab(served.port)
    try:
        while failures(door_study) < 3:  # over SSH
            assert try_wrong_code(login, "ZZZZ-ZZZY", ENTER) == "wrong"
        tab_tries = []
        while len(tab_tries) < 5 and "wait" not in tab_tries:
            tab_tries.append(try_wrong_code(tab, "ZZZZ-ZZZX", ENTER))
        assert "wait" in tab_tries, f"no wait after {failures(door_study)} failures"
        assert len(tab_tries) <= 5  # the tab alone never reached five
        # SSH is made to wait as well now (the waits double: 1, 2, 4 s...).
        assert try_wrong_code(login, "ZZZZ-ZZZW", ENTER) in ("wait", "wrong")
    finally:
        tab.close()
        login.drop()


def test_nothing_typed_reaches_a_shell(served, ssh_server: Sshd, door_study: DoorStudy, tmp_path):
    """Shell syntax typed as a code, in a tab and over SSH, runs nothing; the server starts
    each tab's door by exec (its parent is the server, not a shell)."""
    marker = tmp_path / "ran"
    hostile = f"$(touch {marker}); touch {marker} `touch {marker}`"
    tab = WsTab(served.port)
    login = ssh_server.login()
    try:
        tab.wait_for(ASK_CODE, timeout=40)
        children = children_of(served.process.pid)
        assert children  # this tab's door, the warm spare, a closed tab's door leaving
        for _, argv in children:  # each started by exec: no shell between
            assert argv == [
                sys.executable,
                "-P",
                "-m",
                "wumpus_tui",
                "study",
                "join",
                str(door_study.folder),
            ]
        tab.send(hostile[:38] + ENTER)
        enter_code(login, hostile[:38], ENTER)
        time.sleep(1.0)
        tab.pump()
        assert not marker.exists()
    finally:
        tab.close()
        login.drop()


def children_of(parent: int) -> list[tuple[int, list[str]]]:
    """(pid, argv) of every live child of process `parent`."""
    found = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
            argv = (entry / "cmdline").read_bytes().split(b"\0")[:-1]
        except OSError:
            continue
        if int(fields[1]) == parent and fields[0] != "Z":
            found.append((int(entry.name), [part.decode() for part in argv]))
    return found


def raw_get(port: int, path: str) -> tuple[int, dict[str, str], bytes]:
    """GET `path` exactly as written (no client-side clean-up of `..`)."""
    connection = http.client.HTTPConnection("127.0.0.1", port, timeout=10)
    try:
        connection.putrequest("GET", path, skip_accept_encoding=True)
        connection.endheaders()
        response = connection.getresponse()
        return response.status, dict(response.getheaders()), response.read()
    finally:
        connection.close()


def test_only_the_pages_own_files_are_served_and_no_cookie(served, door_study: DoorStudy):
    """The page and its listed files answer; every other path (the study's files, `..` in any
    spelling, a folder listing, textual-serve's download route) is refused; no answer sets a
    cookie; the page forbids any source but the server."""
    study_bytes = [
        (door_study.folder / name).read_bytes()[:40]
        for name in ("study.toml", "participants.json", "consent.md")
    ]
    status, headers, body = raw_get(served.port, "/")
    assert status == 200 and b"textual.js" in body
    assert "default-src 'none'" in headers["Content-Security-Policy"]
    assert b"googleapis" not in body and b"https://" not in body
    for path in ("/static/js/textual.js", "/static/css/xterm.css", "/static/fonts/RobotoMono.ttf"):
        status, headers, _ = raw_get(served.port, path)
        assert status == 200, path
        assert "Set-Cookie" not in headers
    refused = [
        "/study.toml",
        "/participants.json",
        "/sessions/P001.json",
        "/static/",
        "/static/../study.toml",
        "/static/%2e%2e/%2e%2e/study.toml",
        "/static/..%2fstudy.toml",
        "/static/js/../../../../../etc/passwd",
        "/static//etc/passwd",
        f"/static/{door_study.folder}/study.toml",
        "/static/fonts/RobotoMono-Italic-VariableFont_wght.ttf",
        "/download/x",
        "/ws/../study.toml",
    ]
    for path in refused:
        status, headers, body = raw_get(served.port, path)
        assert status in (400, 403, 404, 405), (path, status)
        assert "Set-Cookie" not in headers
        assert not any(chunk in body for chunk in study_bytes), path
        assert b"root:" not in body


def test_a_websocket_from_another_site_starts_nothing(served):
    """A page elsewhere cannot open a door in this server (the Origin is checked first)."""
    from websockets.sync.client import connect

    opened = len(served.logged_pids("tab opened"))
    with pytest.raises(InvalidStatus):
        connect(f"ws://127.0.0.1:{served.port}/ws", origin="http://evil.example", open_timeout=10)
    assert len(served.logged_pids("tab opened")) == opened


def test_a_hostile_participant_stops_no_one_else(served, door_study: DoorStudy):
    """While P005 plays, another tab pastes 1 MB, sends 1,000 keys in about a second, and a
    third opens and closes 100 times: the server still answers, P005's game still moves,
    and no process is left from the storm."""
    # The wrong codes of this module's other tests count in the study's shared limit (10
    # minutes): start this one with none, or P005's right code may be asked to wait.
    (door_study.folder / ATTEMPTS_NAME).unlink(missing_ok=True)
    player = WsTab(served.port)
    hostile = WsTab(served.port)
    try:
        enter_code(player, door_study.codes["P005"], ENTER)
        try:
            player.wait_for(CONSENT, timeout=30)
        except AssertionError:  # asked to wait by the shared limit: Enter again once allowed
            player.wait_for("try your code again now", timeout=70)
            player.send(ENTER)
            player.wait_for(CONSENT, timeout=30)
        player.send(ENTER)
        player.wait_for(GAME, "Steps this game: 0", timeout=40)
        hostile.wait_for(ASK_CODE, timeout=40)

        hostile.send("\x1b[200~" + "x" * 1_000_000 + "\x1b[201~")  # dropped whole
        hostile.send("\x1b[200~" + "y" * 60_000 + "\x1b[201~")  # under the cap: the app's
        started = time.monotonic()
        for _ in range(1000):
            hostile.send("k")
            time.sleep(0.001)
        sent_in = time.monotonic() - started
        opened = refused = 0
        for _ in range(100):
            try:
                WsTab(served.port).close()
                opened += 1
            except InvalidStatus:  # past the cap: refused with the busy page (no process)
                refused += 1
        assert opened >= 1 and opened + refused == 100
        hostile.pump()
        # The megabyte never reached the app: the server dropped the message whole.
        assert "dropped 1000012 characters" in served.log.read_text(errors="replace")

        status, _, _ = raw_get(served.port, "/")
        assert status in (200, 503)
        player.send(ARROWS["right"])
        player.wait_for("Steps this game: 1", timeout=20)
        deadline = time.monotonic() + 20
        while time.monotonic() < deadline and (
            len(served.join_processes()) > 3 or len(served.tab_pids()) > 2
        ):  # the storm's closed tabs end within seconds: wait for both counts, not one
            time.sleep(0.1)
        # The two tabs and at most one warm spare: the storm left nothing behind.
        assert len(served.tab_pids()) == 2, "the storm left tabs open"
        assert len(served.join_processes()) <= 3, "the storm left processes behind"
        assert sent_in < 10
        assert served.process.poll() is None and not player.closed
    except BaseException:
        player.close()
        hostile.close()
        raise
    # Both tabs stay open: the module's `served` fixture stops the server (SIGTERM) with
    # them open and checks that it exits 0 and that their processes end with it.


def test_a_killed_server_leaves_no_door_behind(tmp_path: Path):
    """SIGKILL to `study serve` (no chance to clean up) with a tab open: the kernel hangs up
    on its children (PR_SET_PDEATHSIG), so the tab's door and the warm spare end too."""
    reason = browser.missing()
    if reason:
        pytest.skip(reason)
    from tests.doors.conftest import assert_no_leftovers, make_door_study

    made = make_door_study(tmp_path / "study", participants=1)
    server = browser.Served(made.folder, tmp_path / "serve.log", max_participants=2)
    tab = WsTab(server.port)
    try:
        tab.wait_for(ASK_CODE, timeout=40)
        assert server.join_processes()
    finally:
        server.process.kill()
        server.process.wait()
        tab.close()
    assert_no_leftovers(made.folder)
