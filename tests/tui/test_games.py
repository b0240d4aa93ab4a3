"""Leaving a game out of learning (issue 11, DESIGN §9): right after it ends, and from the
list of the session's games; reversible, saved at once, shown in the round's summary."""

from __future__ import annotations

from pathlib import Path

from engine.session import SessionStore, session_status
from tests.tui.conftest import build_app, play_one, saved_session
from wumpus_tui.games import learned_from_line
from wumpus_tui.screens.demonstration import NEEDS_A_WIN, DemonstrationScreen
from wumpus_tui.screens.games import GamesScreen
from wumpus_tui.screens.results import ResultsScreen


def _on_disk(folder: Path) -> object:
    (entry,) = SessionStore(folder).list()
    return SessionStore(folder).load(entry.path)


def _footer_keys(app: object) -> dict[str, str]:
    return {
        active.binding.description: key
        for key, active in app.screen.active_bindings.items()
        if active.binding.show
    }


async def test_x_leaves_the_finished_game_out_and_x_again_takes_it_back(sessions_dir: Path) -> None:
    app = build_app(sessions_dir)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("n", "enter")
        assert "Leave out" not in _footer_keys(app)  # not during a game
        await play_one(pilot, app)
        assert _footer_keys(app)["Leave out"] == "x"
        await pilot.press("x")
        saved = _on_disk(sessions_dir)
        assert [d.excluded for d in saved.demonstrations] == [True]  # saved at once
        assert session_status(saved).demonstrations_given == 0  # does not count
        heading = str(app.screen.query_one("#demo-heading").render())
        assert "Game 1 · left out · 0 of 15 counted" in heading
        assert "Left out" in str(app.screen.query_one("#demo-last").render())
        assert _footer_keys(app)["Take back"] == "x"
        await pilot.press("x")
        saved = _on_disk(sessions_dir)
        assert [d.excluded for d in saved.demonstrations] == [False]
        assert session_status(saved).demonstrations_given == 1


async def test_leaving_out_the_rounds_last_game_asks_for_another(sessions_dir: Path) -> None:
    saved_session(sessions_dir, demonstrations=14)
    app = build_app(sessions_dir)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("enter")
        await play_one(pilot, app)
        assert app.screen.round_complete
        await pilot.press("x")
        assert not app.screen.round_complete
        assert "Press Space for the next game" in str(app.screen.query_one("#demo-last").render())
        await pilot.press("space")
        assert isinstance(app.screen, DemonstrationScreen) and not app.screen.game_over
        assert "Game 16 · 14 of 15 counted" in str(app.screen.query_one("#demo-heading").render())


async def test_a_round_without_a_won_game_asks_for_one_in_plain_words(sessions_dir: Path) -> None:
    session = saved_session(sessions_dir, demonstrations=40)
    won = [d for d in session.demonstrations if d.outcome == "goal"]
    assert won, "the fixture's games should include won ones"
    store = SessionStore(sessions_dir)
    demonstrations = [
        d.model_copy(update={"excluded": d.outcome == "goal"}) for d in session.demonstrations
    ]
    session = session.changed(demonstrations=demonstrations)
    store.save(session)
    assert session_status(session).needs_a_win
    app = build_app(sessions_dir)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("enter")
        assert isinstance(app.screen, DemonstrationScreen)
        note = app.screen.query_one("#demo-needs-win")
        assert note.display and str(note.render()) == NEEDS_A_WIN


async def test_games_list_from_results_marks_trained_games_never_drawn_again(
    sessions_dir: Path,
) -> None:
    saved_session(sessions_dir, rounds=1, reviewed=True)
    app = build_app(sessions_dir)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("enter")
        assert isinstance(app.screen, ResultsScreen)
        assert _footer_keys(app)["Games"] == "g"
        await pilot.press("g")
        assert isinstance(app.screen, GamesScreen)
        games = app.screen.query_one("#games-list")
        assert games.option_count == 15
        first = str(games.get_option_at_index(0).prompt)
        assert first.strip().startswith("game 1 · round 0 ·") and "learned from" in first
        await pilot.press("home", "x")  # keyboard only: to the first game, leave it out
        note = str(app.screen.query_one("#games-note").render())
        assert "Game 1 is left out" in note and "never be drawn" in note
        assert "left out" in str(games.get_option_at_index(0).prompt)
        assert _on_disk(sessions_dir).demonstrations[0].excluded
        await pilot.press("enter")  # Enter changes it too: taken back
        assert not _on_disk(sessions_dir).demonstrations[0].excluded
        await pilot.press("escape")
        assert isinstance(app.screen, ResultsScreen)


async def test_games_list_between_games_and_back(sessions_dir: Path) -> None:
    app = build_app(sessions_dir)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("n", "enter")
        await play_one(pilot, app)
        await pilot.press("g")
        assert isinstance(app.screen, GamesScreen)
        games = app.screen.query_one("#games-list")
        assert str(games.get_option_at_index(0).prompt).startswith("› game 1")  # marked
        await pilot.press("x", "escape")
        assert isinstance(app.screen, DemonstrationScreen)
        assert "left out" in str(app.screen.query_one("#demo-heading").render())


def test_the_rounds_summary_names_weights_and_left_out_games(sessions_dir: Path) -> None:
    session = saved_session(sessions_dir, rounds=2)
    first = session.demonstrations[3].model_copy(update={"excluded": True})
    demonstrations = [first if d.id == first.id else d for d in session.demonstrations]
    session = session.changed(demonstrations=demonstrations)
    training_set = [d for d in session.rounds[1].training_set if d != first.id]
    weights = {i: 1.0 for i in training_set}
    session = session.with_round_changes(1, training_set=training_set, training_weights=weights)
    record = session.rounds[1]
    line = learned_from_line(session, record)
    assert line.startswith(f"Learned from {len(record.training_set)} games (won games count fully")
    assert "did not reach the goal 0.3×" in line and "this round's new games 3×" in line
    assert line.endswith("left out: game 4.")
