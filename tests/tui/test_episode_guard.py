"""`EndingGuard` and `LiveEpisode`'s wait count without a terminal: the question before an
ending move changes nothing of the game but the keys it takes (DESIGN §12)."""

from __future__ import annotations

import random

import pytest

from engine.world import WorldConfig
from wumpus_tui.episode import EndingGuard, LiveEpisode


def _play(config: WorldConfig, seed: int, actions: list[int], guard: EndingGuard | None) -> tuple:
    episode = LiveEpisode.start(config, seed)
    asked = 0
    for action in actions:
        if episode.outcome is not None:
            break
        if guard is not None and not guard.press(episode, action):
            asked += 1
            assert guard.press(episode, action)  # the same key again: the move is made
        episode.move(action)
    return tuple(episode.steps), episode.outcome, asked


@pytest.mark.parametrize("slip", [0.0, 0.2])
def test_the_question_changes_no_game(slip: float) -> None:
    config = WorldConfig(slip=slip)
    rng = random.Random(5)
    asked_in_all = 0
    for seed in range(40):
        actions = [rng.randrange(4) for _ in range(30)]
        plain = _play(config, seed, actions, None)
        guarded = _play(config, seed, actions, EndingGuard())
        assert guarded[:2] == plain[:2]  # step for step, slips included
        asked_in_all += guarded[2]
    assert asked_in_all > 10  # the random games did walk into holes and the monster


def test_what_is_asked_about() -> None:
    episode = LiveEpisode.start(WorldConfig(monster_start=2), 0)
    assert episode.ending_ahead(1) is None and episode.ending_ahead(2) is None
    episode.agent = 4  # (1,0): a hole at (1,1) to the right, the path's (2,0) below
    assert episode.ending_ahead(2) == "hole"
    episode.agent, episode.monster = 1, 2  # (0,1) beside the monster at (0,2)
    assert episode.ending_ahead(2) == "eaten"
    episode.monster = 6  # it may step onto (0,2) next, but that is not certain: no question
    assert episode.ending_ahead(2) is None
    state = episode.rng.bit_generator.state
    episode.ending_ahead(2)
    assert episode.rng.bit_generator.state == state  # asking draws nothing from the world


def test_a_guard_switched_off_never_asks() -> None:
    episode = LiveEpisode.start(WorldConfig(), 0)
    episode.agent = 4
    assert EndingGuard(enabled=False).press(episode, 2)
    guard = EndingGuard()
    assert not guard.press(episode, 2) and guard.question.startswith("That is a hole")
    assert not guard.press(episode, 1) and guard.question == ""  # withdrawn, no move


def test_waits_in_a_row_count_moves_that_leave_the_agent_in_place() -> None:
    episode = LiveEpisode.start(WorldConfig(monster_start=8), 0)
    for _ in range(3):
        episode.move(3)  # up from (0,0): the edge
    assert episode.waits_in_a_row == 3
    episode.move(2)
    assert episode.waits_in_a_row == 0
    episode.move(3)
    assert episode.waits_in_a_row == 1
