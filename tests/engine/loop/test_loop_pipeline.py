"""The round pipeline: a save after every stage, resume, cancellation, progress, records."""

from __future__ import annotations

import dataclasses
import pickle

import numpy as np
import pytest
from loop_helpers import naive_session

from engine.errors import Cancelled
from engine.irl import IRLSettings
from engine.loop.pipeline import (
    RoundCancelled,
    RoundOptions,
    pending_round_index,
    round_stages,
    run_round,
)
from engine.session import Session
from engine.session.status import session_status
from engine.simulation import simulate_demonstrations
from engine.stages import PIPELINE_STAGES, RoundProgress, Stage

ALL_DONE = ["sampled", "trained", "evaluated", "attributed", "explained"]


class FakeSave:
    """Records every snapshot the pipeline saves."""

    def __init__(self) -> None:
        self.snapshots: list[Session] = []

    def __call__(self, session: Session) -> None:
        self.snapshots.append(session)

    @property
    def stages(self) -> list[list[str]]:
        return [list(s.rounds[-1].stages_done) for s in self.snapshots]


def test_saves_after_every_stage_and_leaves_the_input_alone(
    session: Session, quick: RoundOptions
) -> None:
    save = FakeSave()
    before = session.model_dump()
    result = run_round(session, save=save, options=quick)
    assert save.stages == [ALL_DONE[: i + 1] for i in range(5)]
    assert session.model_dump() == before  # the caller's session is never mutated
    assert result.rounds[0].stages_done == ALL_DONE
    assert len({id(s) for s in save.snapshots}) == 5  # fresh snapshots, safe across threads
    assert session_status(result).phase == "reviewing"


def test_round_stages_yields_each_new_session_and_saves_nothing(
    session: Session, quick: RoundOptions
) -> None:
    """The pipeline hands its sessions to its caller (the one writer), one per stage."""
    before = session.model_dump()
    yielded = list(round_stages(session, options=quick))
    assert [list(s.rounds[0].stages_done) for s in yielded] == [ALL_DONE[: i + 1] for i in range(5)]
    assert session.model_dump() == before and not session.rounds
    # Each is frozen and shares what did not change: no deep copies.
    assert all(s.demonstrations[0] is session.demonstrations[0] for s in yielded)
    with pytest.raises(Exception, match="frozen"):
        yielded[-1].name = "changed"  # type: ignore[misc]
    with pytest.raises(Exception, match="frozen"):
        yielded[-1].rounds[0].rating = 5  # type: ignore[misc]


def test_the_round_records_what_it_was_trained_with(session: Session, quick: RoundOptions) -> None:
    record = run_round(session, save=lambda _s: None, options=quick).rounds[0]
    assert record.training_set == [d.id for d in session.demonstrations[:15]]
    assert record.hyperparameters is not None
    assert record.hyperparameters.to_irl_settings() == quick.irl_settings
    pipeline = record.pipeline
    assert pipeline.train_seed == record.seed
    assert pipeline.evaluation_episodes == session.loop.episodes
    assert pipeline.evaluation_method == "sampled" and pipeline.attribution_method == "direct"
    assert list(pipeline.stage_seconds) == list(PIPELINE_STAGES)  # one vocabulary, in order
    assert len(record.loss_curve) == pipeline.iterations >= 1
    assert len(record.state_reward) == 16 * 5
    assert np.asarray(record.policy).shape == (16, 16)
    assert record.training_seconds is not None and record.training_seconds > 0
    assert record.evaluation is not None and record.evaluation.episodes == 200
    assert [f.name for f in record.shap][:2] == ["distance_to_goal", "distance_to_hole"]
    values = record.shap_values
    assert values is not None and len(values.values) == len(values.state_ids) > 0
    assert sum(values.weights) == sum(d.length + 1 for d in session.demonstrations)
    assert record.explanation is not None and record.explanation.backend == "offline"


def test_resumes_a_partial_round_from_the_next_stage(session: Session, quick: RoundOptions) -> None:
    full = FakeSave()
    finished = run_round(session, save=full, options=quick)
    after_training = full.snapshots[1]
    assert pending_round_index(after_training) == 0
    resumed = FakeSave()
    result = run_round(after_training, save=resumed, options=quick)
    assert resumed.stages == [ALL_DONE[:3], ALL_DONE[:4], ALL_DONE]
    done, again = finished.rounds[0], result.rounds[0]
    assert again.loss_curve == done.loss_curve  # training was not redone
    assert again.evaluation == done.evaluation
    # Attribution relearned the reward (deterministic for the seed): same Shapley values.
    assert again.shap == done.shap


def test_a_finished_round_is_not_redone(session: Session, quick: RoundOptions) -> None:
    done = run_round(session, save=lambda _s: None, options=quick)
    with pytest.raises(ValueError, match="choice"):
        run_round(done, save=lambda _s: None, options=quick)


def test_cancel_between_stages_keeps_the_saved_ones(session: Session, quick: RoundOptions) -> None:
    save = FakeSave()
    with pytest.raises(RoundCancelled) as caught:
        run_round(session, save=save, options=quick, should_stop=lambda: len(save.snapshots) >= 3)
    assert isinstance(caught.value, Cancelled)
    assert caught.value.stage == Stage.ATTRIBUTE
    assert caught.value.session.rounds[0].stages_done == ALL_DONE[:3]
    assert save.stages == [ALL_DONE[:1], ALL_DONE[:2], ALL_DONE[:3]]
    resumed = FakeSave()
    result = run_round(caught.value.session, save=resumed, options=quick)
    assert result.rounds[0].stages_done == ALL_DONE and len(resumed.snapshots) == 2
    # It crosses a process boundary whole (the experiment's workers report it).
    copy = pickle.loads(pickle.dumps(caught.value))
    assert (str(copy), copy.stage, copy.session) == (
        str(caught.value),
        Stage.ATTRIBUTE,
        caught.value.session,
    )


def test_cancel_during_training_keeps_the_draw(session: Session) -> None:

    options = RoundOptions(irl_settings=IRLSettings(max_iterations=500, min_iterations=500))
    save = FakeSave()
    calls = {"n": 0}

    def stop() -> bool:
        calls["n"] += 1
        return calls["n"] > 20  # a few iterations into training

    with pytest.raises(RoundCancelled) as caught:
        run_round(session, save=save, options=options, should_stop=stop)
    assert caught.value.stage == Stage.TRAIN
    assert save.stages == [["sampled"]]
    assert caught.value.session.rounds[0].stages_done == ["sampled"]


def test_progress_events_are_bounded_and_bracket_each_stage(
    session: Session, quick: RoundOptions
) -> None:
    events: list[RoundProgress] = []
    run_round(session, save=lambda _s: None, options=quick, progress=events.append)
    assert all(isinstance(e, RoundProgress) for e in events)
    with pytest.raises(dataclasses.FrozenInstanceError):
        events[0].fraction = 0.5  # type: ignore[misc]
    for stage in PIPELINE_STAGES:
        mine = [e for e in events if e.stage == stage]
        assert mine[0].fraction == 0.0 and mine[-1].fraction == 1.0
    order = sorted((e.stage for e in events), key=PIPELINE_STAGES.index)
    assert [e.stage for e in events] == order
    assert all(isinstance(e.stage, Stage) for e in events)
    assert len(events) < 40
    assert any(e.loss is not None for e in events if e.stage == Stage.TRAIN)
    assert min(e.overall for e in events) >= 0.0 and max(e.overall for e in events) == 1.0


def test_condition_none_skips_the_explainer_but_keeps_shap(quick: RoundOptions) -> None:
    save = FakeSave()
    result = run_round(naive_session(condition="none"), save=save, options=quick)
    record = result.rounds[0]
    assert record.explanation is None and record.shap is not None
    assert record.stages_done == ALL_DONE[:4] and len(save.snapshots) == 4
    assert session_status(result).phase == "reviewing"


def test_a_corrective_round_trains_on_new_plus_sampled(
    session: Session, quick: RoundOptions
) -> None:
    session = run_round(session, save=lambda _s: None, options=quick)
    session = session.with_round_changes(0, choice="correct")
    with pytest.raises(ValueError, match="needs 5 demonstrations"):
        run_round(session, save=lambda _s: None, options=quick)
    new = simulate_demonstrations(
        session.world.to_config(), "optimal", 5, 9, round=1, first_index=15
    )
    session = session.changed(demonstrations=[*session.demonstrations, *new])
    record = run_round(session, save=lambda _s: None, options=quick).rounds[1]
    assert record.training_set[:5] == [d.id for d in new]
    assert len(record.sampled_ids) == 10 and record.sample_seed is not None
    assert record.training_set[5:] == record.sampled_ids
    assert record.seed != session.rounds[0].seed


def test_exact_evaluation_option(session: Session, quick: RoundOptions) -> None:
    options = dataclasses.replace(quick, exact_evaluation=True)
    record = run_round(session, save=lambda _s: None, options=options).rounds[0]
    assert record.evaluation is not None and record.evaluation.episodes == 0


def test_resume_after_training_explains_the_saved_network(
    session: Session, quick: RoundOptions
) -> None:
    """Review finding: resuming with other settings (new defaults) must not retrain."""
    full = FakeSave()
    finished = run_round(session, save=full, options=quick)
    after_training = full.snapshots[1]
    assert after_training.rounds[0].reward_network
    other = RoundOptions(irl_settings=IRLSettings(max_iterations=3, min_iterations=0))
    result = run_round(after_training, save=FakeSave(), options=other)
    assert result.rounds[0].shap == finished.rounds[0].shap


def test_resume_without_a_saved_network_relearns_with_the_stored_settings(
    session: Session, quick: RoundOptions
) -> None:
    full = FakeSave()
    finished = run_round(session, save=full, options=quick)
    # A file from before networks were kept:
    after_training = full.snapshots[1].with_round_changes(0, reward_network=None)
    other = RoundOptions(irl_settings=IRLSettings(max_iterations=3, min_iterations=0))
    result = run_round(after_training, save=FakeSave(), options=other)
    assert result.rounds[0].shap == finished.rounds[0].shap


def test_stored_settings_of_a_round_from_before_the_smoothness_prior() -> None:
    """A version-2 round stored without the prior (or the people learner's reward) was
    trained without them: migration says so, and relearning uses exactly that."""
    from engine.loop.trained_round import stored_irl_settings
    from engine.session.migration import migrate
    from engine.session.models import RoundRecord

    old = {"reward_bound": 30.0, "max_iterations": 250, "pipeline": {"train_seed": 1}}
    data = migrate({"schema_version": 2, "rounds": [{"index": 0, "hyperparameters": old}]})
    record = RoundRecord.model_validate(data["rounds"][0])
    settings = stored_irl_settings(record)
    assert settings is not None
    assert (settings.reward_spread, settings.time_never_pays) == (0.0, False)
    assert (settings.reward_bound, settings.max_iterations) == (30.0, 250)
    assert record.pipeline.train_seed == 1
    assert stored_irl_settings(RoundRecord(index=0)) is None  # not trained yet
