"""What a participant does at a door, in words the screens show: shared by the SSH and the
browser tests (each door passes its own `send` and `wait_for`).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Protocol

from tests.doors.terminal import Screen, wait_until

ASK_CODE = "the code you were given"
"""On the code screen (study join)."""
CONSENT = "Before you start"
"""On the consent screen."""
GAME = "· Game"
"""On the demonstration screen's header ("Round 0 · Game 1 · 0 of 15 counted")."""
GAME_OVER = "Last game: game"
"""After a game ended ("Last game: game 1, you fell into a hole ...")."""
TOO_SMALL = "make the window larger"
WAIT = "Please wait"
"""After too many wrong codes (the study's shared wait)."""

MOVES = ("right", "down", "down", "right", "down", "right", "up", "left")
"""Moves that end a game on the 4x4 map within a few steps (a hole, the monster or the goal);
repeated until the game is over."""


WRONG = "does not open a session"
"""The study's words for a wrong code."""
PLACEHOLDER = "your code"
"""The empty code field's placeholder (gone while the field holds typed characters)."""
MASK = "•"
"""The code field shows one of these per typed character."""


class Door(Protocol):
    """A participant's end of a door: keys in, words waited for, the screen."""

    screen: Screen

    def send(self, keys: str) -> None: ...

    def pump(self) -> None: ...

    def wait_for(self, *words: str, timeout: float = 20.0) -> None: ...


def try_wrong_code(door: Door, code: str, enter: str, timeout: float = 30.0) -> str:
    """Type a code that opens nothing and wait for the door's answer: "wrong" (the field is
    emptied again) or "wait" (the study's shared wait). Keys typed while a code is being
    checked are cleared with the field, so each try waits for the answer, as a person does.
    """
    door.wait_for(ASK_CODE, timeout=40)
    door.send(code)
    door.wait_for(MASK * 3)
    door.send(enter)
    answer: list[str] = []

    def answered() -> bool:
        flat = door.screen.flat().lower()
        if WAIT.lower() in flat:
            answer.append("wait")
        elif WRONG in flat and PLACEHOLDER in flat and MASK not in flat:
            answer.append("wrong")
        return bool(answer)

    wait_until(door.pump, answered, timeout, lambda: door.screen.text)
    return answer[0]


def enter_code(door: Door, code: str, enter: str) -> None:
    """Type `code` at the code screen and press Enter."""
    door.wait_for(ASK_CODE, timeout=40)
    door.send(code)
    door.send(enter)


def play_one_game(door: Door, arrow: Callable[[str], str], finished_games: int) -> None:
    """From the demonstration screen, move until game `finished_games + 1` is over."""
    from tests.doors.terminal import has_words

    door.wait_for(GAME, timeout=40)
    wanted = f"{GAME_OVER} {finished_games + 1},"
    for step in range(100):
        door.send(arrow(MOVES[step % len(MOVES)]))
        try:
            door.wait_for(wanted, timeout=0.5)
            return
        except AssertionError:
            continue
    raise AssertionError(f"game {finished_games + 1} did not end: {has_words}")
