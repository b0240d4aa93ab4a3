"""The games an explanation names are the games list's (DESIGN §8, §12: one number per game):
same number, same round, same ending, and the list says which rounds learned from each."""

from __future__ import annotations

import re
from pathlib import Path

from engine.loop.explanation_context import explanation_context
from tests.tui.conftest import saved_session
from wumpus_tui.games import GAME_OUTCOME_WORDS, game_rows, learned_from_line

_CAUGHT = re.compile(r"Of the games it learned from, (.*?) (?:was|were) caught by the monster")


def test_the_games_named_in_advice_are_the_games_lists(sessions_dir: Path) -> None:
    session = saved_session(sessions_dir, "Alice", rounds=2)
    session = session.with_excluded(session.demonstrations[5].id, True)  # game 6, not drawn
    record = session.rounds[1]
    assert record.explanation is not None
    advice = " ".join(rec.advice for rec in record.explanation.recommendations)
    named = _CAUGHT.search(advice)
    assert named is not None, advice
    labels = re.findall(r"game \d+", named.group(1))
    rows = {row.label: row for row in game_rows(session)}
    context = explanation_context(session, 1)
    games = {game.label: game for game in context.training_games}
    for label in labels:
        row = rows[label]
        assert row.outcome == "eaten" and games[label].outcome == "eaten"
        assert row.round == games[label].round
        assert 1 in row.used_by  # the list says round 1 learned from it
        assert "round 1" in row.text() or "rounds 0, 1" in row.text()
        assert GAME_OUTCOME_WORDS["eaten"] in row.text()
    again = [label for label in labels if games[label].drawn_again]
    assert again and all(rows[label].round == 0 for label in again)
    assert "from your first 15, " in advice and "used again" in advice
    line = learned_from_line(session, record)
    for label in again:
        assert label in line.split("drawn again from earlier rounds: ")[1]


def test_every_check_kind_has_a_title_on_the_results_screen() -> None:
    from typing import get_args

    from engine.explanation.types import CheckKind
    from wumpus_tui.screens.results import CHECK_TITLES

    assert set(CHECK_TITLES) == set(get_args(CheckKind))


async def test_a_flagged_llm_reply_is_shown_with_its_flag(sessions_dir: Path) -> None:
    """An LLM asks to keep away from the monster of an agent at its best: the reply is shown,
    with the `needless_change` check beside it."""
    from textual.widgets import Static

    from tests.tui.conftest import build_app

    saved_session(sessions_dir, "Alice", rounds=1, contradiction=True, last_win=1.0)
    app = build_app(sessions_dir)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("enter")
        await pilot.pause()
        flags = [
            str(w.render()) for w in app.screen.query(".check-needless_change").results(Static)
        ]
        assert flags and flags[0].startswith("⚠ Not needed (Distance to the monster)")
        assert "already at its best" in flags[0]
        heading = str(app.screen.query_one(".heading", Static).render())
        assert "at its best" in heading
