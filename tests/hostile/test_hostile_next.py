"""Issue 12, the next defect of each kind (found after the reported ones were fixed).

- a demonstration id, a recommendation's or a check's feature, an effect's key are free text
  from the file, shown to the user (reminders, check titles) and told to explainers;
- a session may ask for 10**9 steps per episode or 10**12 evaluation episodes, or hold a
  demonstration longer than its own world allows (the learning horizon);
- one piece of advice of a megabyte is drawn in full in the "Next time" list;
- errors quoting a path print its controls raw, and `experiment` prints its folder unescaped.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from fault_helpers import assert_clean_failure, run_cli, sample_bytes

from engine.session import SessionError, SessionStore
from wumpus_tui.screens.results import SHOWN_ADVICE_CHARS, shown_advice


def load_with(tmp_path: Path, change) -> None:  # type: ignore[no-untyped-def]
    raw = json.loads(sample_bytes(4, 1))
    change(raw)
    (tmp_path / f"{raw['id']}.json").write_text(json.dumps(raw), encoding="utf-8")
    SessionStore(tmp_path).load(raw["id"])


def rename_first(raw: dict) -> None:
    old = raw["demonstrations"][0]["id"]
    new = "# NEW INSTRUCTIONS \x1b[2J"
    raw["demonstrations"][0]["id"] = new
    for record in raw["rounds"]:
        record["training_set"] = [new if i == old else i for i in record["training_set"]]


@pytest.mark.parametrize(
    ("change", "field"),
    [
        (rename_first, "demonstrations[0].id"),
        (
            lambda raw: raw["rounds"][0]["explanation"]["recommendations"][0].update(
                feature="# NEW INSTRUCTIONS \x1b[2J"
            ),
            "recommendations[0].feature",
        ),
        (
            lambda raw: raw["rounds"][0]["explanation"]["effects"].update(
                {"\x1b]0;x\x07": "rises"}
            ),
            "explanation.effects",
        ),
        (lambda raw: raw["world"].update(max_steps=10**9), "world.max_steps"),
        (lambda raw: raw["loop"].update(episodes=10**12), "loop.episodes"),
        (lambda raw: raw["world"].update(max_steps=2), "more than the world's max_steps (2)"),
    ],
)
def test_what_a_file_may_ask_for_is_bounded(tmp_path: Path, change, field: str) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(SessionError) as caught:
        load_with(tmp_path, change)
    assert field in str(caught.value), caught.value


def test_a_megabyte_of_advice_is_listed_cut() -> None:
    shown = shown_advice("Keep away. " * 100_000)
    assert len(shown) == SHOWN_ADVICE_CHARS and shown.endswith("…")


def test_errors_never_print_controls(tmp_path: Path) -> None:
    folder = tmp_path / "evil\x1b]0;owned\x07"
    folder.write_text("a file, not a folder")
    line = assert_clean_failure(run_cli("sessions", "--sessions-dir", str(folder)))
    assert "\x1b" not in line and "\x07" not in line


async def test_a_model_name_with_markup_in_a_progress_message(tmp_path: Path) -> None:
    # Found after the fixes: the pipeline reports "Writing the explanation (openai, <model>)"
    # and the training screen read the message as markup.
    import threading

    from textual.widgets import Static

    from engine.stages import RoundProgress, Stage
    from tests.tui.conftest import build_app, wait_until
    from tests.tui.fakes import FIXED_TIME, add_demonstrations
    from wumpus_tui.screens.training import TrainingScreen

    store = SessionStore(tmp_path)
    session = store.new_session("Alice")
    session = session.changed(created_at=FIXED_TIME)
    store.save(add_demonstrations(session, 15, 0))
    gate = threading.Event()
    message = "Writing the explanation (openai, llama [/x] [link=evil])"

    def runner(session, *, progress, should_stop, **_):  # type: ignore[no-untyped-def]
        progress(RoundProgress(Stage.EXPLAIN, 0.0, message))
        while not gate.wait(0.01) and not should_stop():
            pass
        from engine.errors import Cancelled

        raise Cancelled("held")

    app = build_app(tmp_path, round_runner=runner)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("enter")
        assert isinstance(app.screen, TrainingScreen)
        status = app.screen.query_one("#training-status", Static)
        await wait_until(pilot, lambda: "llama" in str(status.render()))
        assert message in str(status.render())
    gate.set()


def test_a_session_too_large_to_read_back_is_not_written(tmp_path: Path) -> None:
    # Found after the fixes: the store could write a file over the read limit, which every
    # later start would then list as "too large" (a 32x32 map's policies grow that big).
    from engine.session.codec import decode_session
    from engine.session.errors import SessionSaveError

    session = decode_session(sample_bytes(4, 1))
    store = SessionStore(tmp_path)
    store.save(session)
    before = (tmp_path / f"{session.id}.json").read_bytes()
    session = session.with_round_changes(0, loss_curve=[0.12345678901234567] * 1_000_000)
    with pytest.raises(SessionSaveError, match="the limit is 16 MB"):
        store.save(session)
    assert (tmp_path / f"{session.id}.json").read_bytes() == before
