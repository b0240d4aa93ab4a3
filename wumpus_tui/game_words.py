"""The game's words: the legend, the rules and scoring, the monster, the notices.

One place, so the game screen and help say the same things in the same words (DESIGN §3).
"""

from __future__ import annotations

from wumpus_tui.episode import STALL_WAITS

LEGEND = (
    "A you",
    "M monster",
    "H hole",
    "G goal",
    "S start",
    "+ monster's path",
    "· ice",
    "X caught",
)
"""The grid's letters, one item each (the legend breaks lines between items only)."""

MONSTER = "The monster (M) moves one square a turn along its path (+) and turns back at random."
"""How the monster moves (DESIGN §3: a random neighbour on its track each step)."""

STALL_NOTICE = (
    f"{STALL_WAITS} waits in a row: a game left standing teaches the agent to stand still. "
    "Walk on to G, press r to start again, or leave the game out with x when it ends."
)
"""Said once a game, after `STALL_WAITS` waits in a row: otherwise a game of waits is first
named by the explanation, after the agent has learned from it."""

SCORING = "Score: +50 the goal, −1 a step, −10 caught, −5 a hole."
"""The game's scoring, in the words help uses too (DESIGN §3)."""

NEEDS_A_WIN = (
    "None of this round's games reached the goal yet. Play one more that does: the agent "
    "needs at least one good game to learn from."
)
"""Said when a round has its games but none it may learn from reached the goal (DESIGN §9)."""


def limit_text(max_steps: int) -> str:
    """The step limit in words ("A game ends after 100 steps.")."""
    return f"A game ends after {max_steps} steps."
