"""A demonstration in progress: the joint state, the steps so far, the world's randomness.

Game state lives here, not in widgets (Textual's "attributes down"): the demonstration screen
owns one `LiveEpisode`, feeds it key presses, and hands the grid widget a `GridState` to draw.
Textual-free, so it is tested and benchmarked without a terminal.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from engine.demonstrations import Demonstration, Step
from engine.session import Session, session_status
from engine.world import WorldConfig, WorldMap
from engine.world.dynamics import move_table, outcome_before_monster_moves, sample_step

OUTCOME_WORDS = {
    "goal": "reached the goal",
    "hole": "fell into a hole",
    "eaten": "was eaten by the monster",
    "timeout": "ran out of moves",
}
"""How an outcome of the agent is said to the user."""

YOUR_OUTCOME_WORDS = {**OUTCOME_WORDS, "eaten": "were caught by the monster"}
"""How the outcome of the user's own game is said ("you ...")."""

STALL_WAITS = 15
"""Waits in a row (moves that leave the agent in place) after which the game screen says,
once a game, that a game left standing teaches the agent to stand still."""

ENDING_QUESTIONS = {
    "hole": "That is a hole. Press the same key again to step in, any other key to stay.",
    "eaten": (
        "The monster is there. Press the same key again to step onto it, any other key to stay."
    ),
}
"""What the game asks before a move that would certainly end it (`EndingGuard`)."""


@dataclass(frozen=True)
class GridState:
    """What the grid widget draws: the map and where the agent and the monster stand."""

    world_map: WorldMap
    agent: int
    monster: int
    outcome: str | None = None


def episode_seed(base_seed: int, session_seed: int, index: int, attempt: int) -> list[int]:
    """The seed of one episode, so a given session and key sequence always plays the same."""
    return [base_seed, session_seed, index, attempt]


@dataclass
class LiveEpisode:
    """One episode being played by key presses; `move` returns the Demonstration when it ends."""

    config: WorldConfig
    rng: np.random.Generator
    agent: int = -1
    monster: int = -1
    steps: list[Step] = field(default_factory=list)
    outcome: str | None = None

    @classmethod
    def start(cls, config: WorldConfig, seed: list[int] | int) -> LiveEpisode:
        """A fresh episode: the agent on S, the monster placed as the world says."""
        rng = np.random.default_rng(seed)
        world_map = config.world_map
        if config.monster_start == "random":
            monster = int(world_map.track[int(rng.integers(len(world_map.track)))])
        else:
            monster = int(config.monster_start)
        return cls(config=config, rng=rng, agent=world_map.start, monster=monster)

    @property
    def state(self) -> GridState:
        """The grid to draw now."""
        return GridState(self.config.world_map, self.agent, self.monster, self.outcome)

    def move(self, action: int) -> bool:
        """Take one step with the intended `action`; True when the episode has just ended."""
        if self.outcome is not None:
            return False
        executed, agent, monster, outcome, reward = sample_step(
            self.config.world_map, self.config.slip, self.agent, self.monster, action, self.rng
        )
        self.steps.append(
            Step(
                agent=self.agent,
                monster=self.monster,
                intended_action=action,
                executed_action=executed,
                reward=reward,
            )
        )
        self.agent, self.monster = agent, monster
        if outcome is None and len(self.steps) >= self.config.max_steps:
            outcome = "timeout"
        self.outcome = outcome
        return outcome is not None

    def ending_ahead(self, action: int) -> str | None:
        """ "hole" or "eaten" when the intended `action`, if the ice holds, certainly ends the
        game: the cell it leads to is a hole, or the monster's cell now. None otherwise.

        The world's deterministic move (`move_table`), before any slip and without the
        monster's next move: where the monster will step is random, so only what is certain
        is asked about. Draws nothing from the episode's randomness.
        """
        if self.outcome is not None:
            return None
        world_map = self.config.world_map
        target = int(move_table(world_map)[self.agent, action])
        outcome = outcome_before_monster_moves(world_map, target, self.monster)
        return outcome if outcome in ("hole", "eaten") else None

    @property
    def waits_in_a_row(self) -> int:
        """The last steps, counted back, that left the agent where it was (a move into the
        edge of the map, meant or slipped)."""
        count, agent = 0, self.agent
        for step in reversed(self.steps):
            if step.agent != agent:
                break
            count += 1
        return count

    @property
    def slipped(self) -> bool:
        """True if the ice turned the last step into another direction."""
        return bool(self.steps) and self.steps[-1].executed_action != self.steps[-1].intended_action

    def to_demonstration(
        self, demo_id: str, round_index: int, clock: Callable[[], str]
    ) -> Demonstration:
        """The finished episode as a session record (ValueError while it is still going)."""
        if self.outcome is None:
            raise ValueError("the episode has not ended yet")
        return Demonstration(
            id=demo_id,
            round=round_index,
            steps=tuple(self.steps),
            final_agent=self.agent,
            final_monster=self.monster,
            outcome=self.outcome,
            source="human",
            created_at=clock(),
            **{"return": float(sum(step.reward for step in self.steps))},
        )


def game_heading(session: Session, finished: Demonstration | None = None) -> str:
    """ "Round 0 · Game 9 · 8 of 15 counted": the game on screen and the round's count.

    The number is the one the games list, the explanation, the farewell and the export use
    (`Session.game_label`: the session's Nth game, left-out games included); a game being
    played is numbered as it will be saved, after every other. The count is the round's
    games the agent will learn from. `finished`: the game whose board is still shown.
    """
    status = session_status(session)
    kind = "" if status.round == 0 else " (corrective)"
    if finished is not None:
        state = " · left out" if finished.excluded else " (finished)"
        game = session.game_label(finished.id).capitalize() + state
    else:
        game = f"Game {len(session.demonstrations) + 1}"
    counted = f"{status.demonstrations_given} of {status.demonstrations_needed} counted"
    return f"Round {status.round}{kind} · {game} · {counted}"


@dataclass
class EndingGuard:
    """Asks before a move that would certainly end the game; the same key again makes it.

    Why: one wrong key (Down meant Right) ended many games of a hesitant person, each then
    to be left out and played again. The question is never a step: it does not reach the
    demonstration and draws nothing from the world's randomness, so the move, once made,
    slips (or not) exactly as it would have without the question. Any other key only
    withdraws the question (it is not a move itself: a key pressed in doubt moves nothing).
    """

    enabled: bool = True
    """The session's `loop.confirm_endings`."""
    pending: int | None = None
    """The action asked about, until the next key."""
    ending: str | None = None
    """What it would end in: "hole" or "eaten"."""

    def press(self, episode: LiveEpisode, action: int) -> bool:
        """A movement key: True when `episode` should now make the move, False when the key
        asked the question or withdrew it."""
        if self.pending is not None:
            confirmed = action == self.pending
            self.withdraw()
            return confirmed
        ending = episode.ending_ahead(action) if self.enabled else None
        if ending is None:
            return True
        self.pending, self.ending = action, ending
        return False

    def withdraw(self) -> bool:
        """Drop the question (another key, a new game); True if one was asked."""
        asked = self.pending is not None
        self.pending = self.ending = None
        return asked

    @property
    def question(self) -> str:
        """The question on screen now ("" when none is asked)."""
        return ENDING_QUESTIONS[self.ending] if self.ending is not None else ""


def replay_frames(demonstration: Demonstration, world_map: WorldMap) -> list[GridState]:
    """Every state of an episode, s_0 ... s_T, as grids for the replay to animate."""
    frames = [GridState(world_map, a, m) for a, m in demonstration.states()]
    last = frames[-1]
    frames[-1] = GridState(world_map, last.agent, last.monster, demonstration.outcome)
    return frames
