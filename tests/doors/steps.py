"""What a participant does at a door, in words the screens show: shared by the SSH and the
browser tests (each door passes its own `send` and `wait_for`).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Protocol

ASK_CODE = "the code you were given"
"""On the code screen (study join)."""
CONSENT = "Before you start"
"""On the consent screen."""
GAME = "Demonstration"
"""On the demonstration screen's header ("Round 0 · Demonstration 1 of 15")."""
GAME_OVER = "Last game: game"
"""After a game ended ("Last game: game 1, you fell into a hole ...")."""
TOO_SMALL = "make the window larger"
WAIT = "Please wait"
"""After too many wrong codes (the study's shared wait)."""

MOVES = ("right", "down", "down", "right", "down", "right", "up", "left")
"""Moves that end a game on the 4x4 map within a few steps (a hole, the monster or the goal);
repeated until the game is over."""


class Door(Protocol):
    """A participant's end of a door: keys in, words waited for."""

    def send(self, keys: str) -> None: ...

    def wait_for(self, *words: str, timeout: float = 20.0) -> None: ...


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
