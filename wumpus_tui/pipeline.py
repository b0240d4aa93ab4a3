"""The seam between the app and the engine's round pipeline (`engine.loop.run_round`).

The App's worker calls a `RoundRunner`; the default one imports `engine.loop` (and with it
torch) only when a round trains, so the first frame stays light. Tests and benchmarks inject
a fake runner, or the real one with small settings, through `make_app(round_runner=...)`.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from typing import Any, Protocol

from engine.session import Session
from wumpus_tui.messages import ProgressInfo

ProgressCallback = Callable[[ProgressInfo], None]


class RoundRunner(Protocol):
    """Runs sample → train → evaluate → attribute → explain for the session's pending round.

    Never mutates `session`: it hands a fresh snapshot to `save(snapshot)` after every
    finished stage and returns the final one. Reports through `progress`, and raises
    `engine.errors.Cancelled` once `should_stop()` is true. Runs in a worker thread: it must
    not touch the UI.
    """

    def __call__(
        self,
        session: Session,
        *,
        explainer_settings: Any,
        progress: ProgressCallback,
        should_stop: Callable[[], bool],
        save: Callable[[Session], None],
    ) -> Session:
        """Run the round."""
        ...


def session_explainer_settings(session: Session, settings: Any) -> Any:
    """The explainer settings for `session`: its chosen backend, keys and models from `settings`.

    `settings` None reads the environment (DESIGN §8), as the CLI would; the session's
    backend wins over WUMPUS_TUI_EXPLAINER. Raises ValueError for a bad variable.
    """
    from engine.explanation import resolve_explainer_settings

    return resolve_explainer_settings(session.explainer, os.environ, base=settings)


def round_sends_data_away(session: Session, settings: Any) -> bool:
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


def engine_round_runner(options: Any = None) -> RoundRunner:
    """A runner on `engine.loop.run_round` with `RoundOptions` (None: the defaults)."""

    def run(
        session: Session,
        *,
        explainer_settings: Any,
        progress: ProgressCallback,
        should_stop: Callable[[], bool],
        save: Callable[[Session], None],
    ) -> Session:
        from engine.explanation import make_explainer
        from engine.loop import run_round

        def relay(report: Any) -> None:
            progress(
                ProgressInfo(
                    report.stage, report.fraction, report.message, report.loss, report.overall
                )
            )

        explainer = make_explainer(session_explainer_settings(session, explainer_settings))
        return run_round(
            session,
            save=save,
            options=options,
            explainer=explainer,
            progress=relay,
            should_stop=should_stop,
        )

    return run


default_round_runner: RoundRunner = engine_round_runner()
"""The production runner: the engine's defaults (1000 evaluation episodes, full training)."""
