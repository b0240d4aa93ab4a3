"""The session package and its neighbours: heavy imports kept out, the world mirrored, threads."""

from __future__ import annotations

import dataclasses
import subprocess
import sys
import threading

import pytest
from conftest import make_session

from engine.session import SessionStore, WorldSettings


def test_importing_sessions_pulls_in_nothing_heavy() -> None:
    code = (
        "import sys, engine.session; "
        "print(sorted(m for m in ('torch', 'shap', 'textual', 'rich', 'matplotlib', 'openai') "
        "if m in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


def test_world_settings_mirror_world_config() -> None:
    from engine.world import WorldConfig

    config_fields = {f.name: f.default for f in dataclasses.fields(WorldConfig)}
    settings_fields = {n: f.default for n, f in WorldSettings.model_fields.items()}
    assert settings_fields == config_fields


def test_training_settings_mirror_irl_settings() -> None:
    """A round's stored learner settings are `IRLSettings`' fields with its defaults."""
    from engine.irl import IRLSettings
    from engine.session import TrainingSettings

    irl_fields = {f.name: f.default for f in dataclasses.fields(IRLSettings)}
    stored = {n: f.default for n, f in TrainingSettings.model_fields.items()}
    assert stored == irl_fields
    paper = IRLSettings.paper()
    assert TrainingSettings.of(paper).to_irl_settings() == paper
    with pytest.raises(ValueError, match="hidden_size"):
        TrainingSettings(hidden_size=0)  # the learner's own checks run on load


def test_saves_from_several_threads_do_not_collide(store: SessionStore) -> None:
    handle = store.create("Threads")
    handle.session = handle.session.changed(demonstrations=make_session(15).demonstrations)
    session = handle.session
    errors: list[BaseException] = []

    def save_often() -> None:
        try:
            for _ in range(5):
                handle.save()
        except BaseException as error:  # collected for the assertion below
            errors.append(error)

    threads = [threading.Thread(target=save_often) for _ in range(4)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    handle.close()
    assert errors == []
    assert store.load(session.id) == session
