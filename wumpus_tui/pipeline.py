"""The seam between the app and the engine's round pipeline (`engine.loop.round_stages`).

A `RoundRunner` is an iterator of sessions: it yields a new `Session` after every finished
stage and never writes a file, so the App alone saves (one writer). The default one imports
`engine.loop` (and with it torch) only when a round trains, so the first frame stays light.
Tests and benchmarks inject a fake runner, or the real one with small settings, through
`make_app(round_runner=...)`.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterator
from typing import TYPE_CHECKING, Protocol

if TYPE_CHECKING:
    from engine.explanation import ExplainerSettings
    from engine.loop import RoundOptions
    from engine.session import Session
    from engine.stages import ProgressListener

PROGRESS_INTERVAL = 0.05
"""Seconds between two progress events of a stage the app is shown (at most 20 a second);
the engine's one throttle applies it (`RoundOptions.progress_interval`)."""


class RoundRunner(Protocol):
    """Runs sample → train → evaluate → attribute → explain for the session's pending round.

    Yields a new session after every finished stage and never mutates `session`. Reports
    through `progress`, and raises `engine.errors.Cancelled` once `should_stop()` is true. Runs
    in a worker thread: it must not touch the UI, nor write the session (the App does).
    """

    def __call__(
        self,
        session: Session,
        *,
        explainer_settings: ExplainerSettings | None,
        progress: ProgressListener,
        should_stop: Callable[[], bool],
    ) -> Iterator[Session]:
        """Run the round, one yielded session per finished stage."""
        ...


def session_explainer_settings(
    session: Session, settings: ExplainerSettings | None
) -> ExplainerSettings:
    """The explainer settings for `session`: its chosen backend, keys and models from `settings`.

    `settings` None reads the environment (DESIGN §8), as the CLI would; the session's
    backend wins over WUMPUS_TUI_EXPLAINER. Raises ValueError for a bad variable.
    """
    from engine.explanation import resolve_explainer_settings

    return resolve_explainer_settings(session.explainer, os.environ, base=settings)


def round_sends_data_away(session: Session, settings: ExplainerSettings | None) -> bool:
    """True when this session's round will send its numbers to an online explainer.

    Decided from what the round really uses: the session's backend (not the environment's)
    and only under the 'explained' condition, the one that runs the explainer.
    """
    if session.condition != "explained":
        return False
    try:
        chosen = session_explainer_settings(session, settings)
    except ValueError:  # a bad environment fails the round itself; the backend is known
        return session.explainer != "offline"
    return bool(chosen.sends_data_away)


def engine_round_runner(options: RoundOptions | None = None) -> RoundRunner:
    """A runner on `engine.loop.round_stages` with `RoundOptions` (None: the defaults, with
    the app's `PROGRESS_INTERVAL`)."""

    def run(
        session: Session,
        *,
        explainer_settings: ExplainerSettings | None,
        progress: ProgressListener,
        should_stop: Callable[[], bool],
    ) -> Iterator[Session]:
        from engine.explanation import make_explainer
        from engine.loop import RoundOptions, round_stages

        explainer = make_explainer(session_explainer_settings(session, explainer_settings))
        return round_stages(
            session,
            options=options or RoundOptions(progress_interval=PROGRESS_INTERVAL),
            explainer=explainer,
            progress=progress,
            should_stop=should_stop,
        )

    return run


default_round_runner: RoundRunner = engine_round_runner()
"""The production runner: the engine's defaults (1000 evaluation episodes, full training)."""
