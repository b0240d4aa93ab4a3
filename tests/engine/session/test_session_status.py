"""Where a session stands, derived from its content, for each phase."""

from __future__ import annotations

from conftest import make_demo, make_round, make_session

from engine.session import Interview, LoopSettings, Session, session_status


def _status(session: Session) -> tuple[str, int, int, int, str]:
    s = session_status(session)
    return s.phase, s.round, s.demonstrations_given, s.demonstrations_needed, s.describe()


def test_demonstrating() -> None:
    assert _status(make_session(0, rounds=0)) == (
        "demonstrating",
        0,
        0,
        15,
        "Demonstration 1 of 15",
    )
    assert _status(make_session(7, rounds=0))[-1] == "Demonstration 8 of 15"


def test_counts_are_settings() -> None:
    session = make_session(2, rounds=0)
    session = session.changed(loop=LoopSettings(initial_demonstrations=3))
    assert _status(session)[-1] == "Demonstration 3 of 3"


def test_training_until_the_round_is_complete() -> None:
    session = make_session(15, rounds=0)
    assert _status(session) == (
        "training",
        0,
        15,
        15,
        "Round 0: 15 demonstrations ready — not yet trained",
    )
    session.rounds.append(make_round(0, ["d000"], done=False))  # started, interrupted
    assert _status(session)[0] == "training"
    session = session.with_round_changes(0, evaluation=make_round(0, ["d000"]).evaluation)
    assert _status(session)[0] == "training"  # 'explained' still needs SHAP and explanation
    session = session.changed(condition="none")
    assert _status(session)[0] == "reviewing"  # metrics only: the evaluation is enough


def test_reviewing_then_rating() -> None:
    session = make_session(15, rounds=1)
    assert _status(session) == (
        "reviewing",
        0,
        15,
        15,
        "Round 0 trained — results not yet reviewed",
    )
    session = session.with_round_changes(
        0, stages_done=[*session.rounds[0].stages_done, "reviewed"]
    )
    assert _status(session)[::4] == ("rating", "Round 0 reviewed — waiting for your rating")
    session = session.with_round_changes(0, rating=5)
    assert _status(session)[-1] == "Round 0 rated 5 of 7 — choose: correct or finish"


def test_correct_leads_to_the_next_rounds_demonstrations() -> None:
    session = make_session(15, rounds=1)
    session = session.with_round_changes(0, rating=3, choice="correct")
    assert _status(session) == (
        "correcting",
        1,
        0,
        5,
        "Round 1: corrective demonstration 1 of 5",
    )
    session = session.changed(
        demonstrations=[*session.demonstrations, *(make_demo(15 + k, round=1) for k in range(5))]
    )
    assert _status(session)[:4] == ("training", 1, 5, 5)


def test_later_rounds() -> None:
    session = make_session(15, rounds=3)
    assert _status(session)[:2] == ("reviewing", 2)
    assert _status(session)[-1] == "Round 2 trained — results not yet reviewed"


def test_finished_by_choice_or_interview() -> None:
    session = make_session(15, rounds=2)
    session = session.with_round_changes(1, rating=6, choice="finish")
    assert _status(session)[:2] == ("finished", 1)
    assert _status(session)[-1] == "Finished after 2 rounds — closing questions not answered"
    session = session.changed(interview=Interview(answers={}, completed_at="2026-12-13T22:00:00Z"))
    assert _status(session)[-1] == "Finished after 2 rounds"
    early = make_session(4, rounds=0)
    early = early.changed(interview=Interview(answers={"improve": "More time."}))  # quit mid-way
    assert _status(early)[0] == "finished"
    assert session_status(early).interview_done is False
    assert _status(early)[-1] == "Finished after 1 round — closing questions not answered"


def test_excluded_games_do_not_count_and_a_round_needs_a_won_game() -> None:
    session = make_session(15, rounds=0)
    session = session.changed(
        demonstrations=[d.model_copy(update={"outcome": "eaten"}) for d in session.demonstrations]
    )
    status = session_status(session)
    assert (status.phase, status.demonstrations_needed, status.needs_a_win) == (
        "demonstrating",
        16,
        True,
    )
    assert status.describe() == "Demonstration 16 of 16 (one that reaches the goal)"
    session = session.changed(
        demonstrations=[
            *session.demonstrations[:-1],
            session.demonstrations[-1].model_copy(update={"outcome": "goal", "excluded": True}),
        ]
    )
    status = session_status(session)
    assert (status.demonstrations_given, status.excluded, status.needs_a_win) == (14, 1, False)
    assert status.describe() == "Demonstration 15 of 15"
    session = session.with_demonstration(make_demo(15, outcome="goal"))
    assert session_status(session).phase == "training"
