"""The SSH door against a real OpenSSH sshd (issue 26): the README's `Match User` block, a
participant's code, consent and a game over `ssh -tt`, a dropped connection, resume, and the
account's limits (no command, no shell, no environment but TERM and LANG).
"""

from __future__ import annotations

import time
from collections.abc import Iterator

import pytest

from tests.doors.conftest import DoorStudy
from tests.doors.processes import environment_of, processes_naming, wait_for_no_processes
from tests.doors.sshd import Login, Sshd
from tests.doors.steps import ASK_CODE, CONSENT, GAME, TOO_SMALL, enter_code, play_one_game
from tests.doors.terminal import ARROWS, ENTER

CTRL_Q = "\x11"


def join_pids(study: DoorStudy) -> set[int]:
    """The `study join` processes sshd started for `study`."""
    return {pid for pid, command in processes_naming(str(study.folder)) if "join" in command}


@pytest.fixture
def logins(ssh_server: Sshd) -> Iterator[list[Login]]:
    """The logins a test opens, dropped at its end whatever happened (a failed test leaves no
    ssh client, so no door, behind)."""
    opened: list[Login] = []
    yield opened
    for login in opened:
        if login.child.isalive():
            login.drop()


def test_code_consent_game_then_a_drop_then_resume(
    ssh_server: Sshd, door_study: DoorStudy, logins: list[Login]
):
    """A whole visit: code, consent, a game; the line drops mid-game (the ssh client is
    killed); the door saves and leaves; logging in again resumes after the finished game."""
    login = ssh_server.login()
    logins.append(login)
    enter_code(login, door_study.codes["P001"], ENTER)
    login.wait_for(CONSENT, timeout=30)
    login.send(ENTER)
    play_one_game(login, ARROWS.__getitem__, finished_games=0)
    login.send(" ")  # the next game
    login.wait_for(f"{GAME} 2 ·")
    login.send(ARROWS["right"])  # a step into game 2, then the line drops
    login.drop()
    left = wait_for_no_processes(f"join {door_study.folder}", 30)
    assert not left, f"the door outlived the dropped connection: {left}"
    assert door_study.games("P001") == 1

    again = ssh_server.login()
    logins.append(again)
    enter_code(again, door_study.codes["P001"], ENTER)
    again.wait_for(f"{GAME} 2 ·", timeout=30)  # consent given before: straight to game 2
    again.drop()  # the module's fixture checks that the door left
    assert door_study.games("P001") == 1


def test_a_command_asked_for_runs_the_door_instead(
    ssh_server: Sshd, door_study: DoorStudy, tmp_path, logins: list[Login]
):
    """`ssh host CMD` runs `study join`, never CMD; a variable the client sends (SendEnv,
    SetEnv) does not reach the door: only TERM and LANG do."""
    marker = tmp_path / "ran"
    before = join_pids(door_study)
    login = ssh_server.login(
        "touch",
        str(marker),
        env={"LANG": "C.UTF-8", "LC_ALL": "C.UTF-8", "WUMPUS_PROBE": "from-the-client"},
        options=("SendEnv=WUMPUS_PROBE", "SetEnv=WUMPUS_SET=1"),
    )
    logins.append(login)
    login.wait_for(ASK_CODE, timeout=40)
    assert not marker.exists()
    (pid,) = join_pids(door_study) - before  # this login's door
    environment = environment_of(pid)
    assert "WUMPUS_PROBE" not in environment and "WUMPUS_SET" not in environment
    assert "LC_ALL" not in environment
    assert environment["TERM"] == "xterm-256color" and environment["LANG"] == "C.UTF-8"
    assert environment["SSH_ORIGINAL_COMMAND"] == f"touch {marker}"  # asked, never run
    login.send(CTRL_Q)
    login.wait_closed()
    assert not marker.exists()
    deadline = time.monotonic() + 30
    while pid in join_pids(door_study) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert pid not in join_pids(door_study), "the door outlived its quit"


def test_a_dumb_terminal_without_a_locale_still_shows_the_door(
    ssh_server: Sshd, door_study: DoorStudy, logins: list[Login]
):
    """TERM=dumb and no LANG on either side (one login for both, to keep the suite quick):
    the code screen still reads."""
    before = join_pids(door_study)
    login = ssh_server.login(env={"TERM": "dumb"})
    logins.append(login)
    login.wait_for(ASK_CODE, timeout=40)
    (pid,) = join_pids(door_study) - before
    environment = environment_of(pid)
    assert environment["TERM"] == "dumb" and "LANG" not in environment
    # Dropped by `logins`; the module's fixture checks that the door left.


def test_a_tiny_window_is_asked_to_grow(
    ssh_server: Sshd, door_study: DoorStudy, logins: list[Login]
):
    """A 40x12 terminal gets the too-small screen, not a squeezed door."""
    login = ssh_server.login(columns=40, lines=12)
    logins.append(login)
    login.wait_for(TOO_SMALL, timeout=40)
    # Dropped by `logins`; the module's fixture checks that the door left.
