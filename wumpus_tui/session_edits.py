"""What a screen asks of the open session, as messages, and the App's writer that carries it out.

Why (issue 15): the App is the session's one writer. Screens never change the session; they
post what the user did (a game finished, a round seen or rated, a game left out, the
interview answered) and the App applies it, saves it in a thread (a 16x16 session is 800 KB,
tens of ms to encode and write: too long for the event loop) and then calls the screen back
with the outcome. Messages up, calls down.

Order: the App handles one message at a time, so keys that reach it after an edit wait for
its save; a key already on its way is read against the session as it was, and the screens
drop those (`saving`), as they drop moves typed ahead of a finished board. A quit queues
behind the edits already posted (`Exits`), so it never saves over an answer being stored.
"""

from __future__ import annotations

import asyncio
from collections.abc import Callable
from typing import TYPE_CHECKING, Any, ClassVar

from textual.message import Message

if TYPE_CHECKING:
    from textual.screen import Screen

    from engine.session import Interview, Session
    from engine.stages import Stage
    from wumpus_tui.app import WumpusApp
    from wumpus_tui.episode import LiveEpisode

SavedReply = Callable[[str | None], object]
"""Called on the event loop once the edit is settled: the save's failure in words, or None."""


class SessionEdit(Message):
    """A screen's request that the App change the open session and save it.

    `then` is called once the save is done (or failed). An edit whose `asker` (the screen
    that posted it) has left the screen stack before the App takes it is dropped, reply and
    all. `kept_unsaved`: the change stays in the open session even if the save fails (the
    error is shown and the next save writes it), for what cannot be done again; otherwise a
    failed save changes nothing.
    """

    kept_unsaved: ClassVar[bool] = False

    def __init__(self, asker: Screen[Any], then: SavedReply | None = None) -> None:
        super().__init__()
        self.asker = asker
        self.then = then

    def applied_to(self, session: Session, clock: Callable[[], str]) -> Session:
        """The session with this change made (a new value: sessions are frozen)."""
        raise NotImplementedError


class GameFinished(SessionEdit):
    """A game ended: numbered, added to the round being played, saved; kept unsaved (a game
    cannot be played again)."""

    kept_unsaved = True

    def __init__(
        self, asker: Screen[Any], episode: LiveEpisode, then: SavedReply | None = None
    ) -> None:
        super().__init__(asker, then)
        self.episode = episode
        """The finished episode (it takes no more moves)."""

    def applied_to(self, session: Session, clock: Callable[[], str]) -> Session:
        """The session with the game under the next id, in the current round."""
        from engine.session import session_status

        demo_id = session.next_demonstration_id()
        round_index = session_status(session).round
        return session.with_demonstration(
            self.episode.to_demonstration(demo_id, round_index, clock)
        )


class RoundChanged(SessionEdit):
    """A round was seen or rated: `stages` join its `stages_done` (once each) and `fields`
    replace its own; kept unsaved. The stages are added to the round as it stands when the
    App applies the edit, so two edits posted from one view never undo each other."""

    kept_unsaved = True

    def __init__(
        self,
        asker: Screen[Any],
        index: int,
        *,
        stages: tuple[Stage, ...] = (),
        then: SavedReply | None = None,
        **fields: Any,
    ) -> None:
        super().__init__(asker, then)
        self.index = index
        self.stages = stages
        self.fields = fields

    def applied_to(self, session: Session, clock: Callable[[], str]) -> Session:
        """The session with the round's stages added and its fields replaced."""
        done = list(session.rounds[self.index].stages_done)
        done += [stage for stage in self.stages if stage not in done]
        return session.with_round_changes(self.index, stages_done=done, **self.fields)


class GameExclusionChanged(SessionEdit):
    """Leave a game out of learning, or take that back: changed only once it is saved."""

    def __init__(
        self,
        asker: Screen[Any],
        demonstration_id: str,
        excluded: bool,
        then: SavedReply | None = None,
    ) -> None:
        super().__init__(asker, then)
        self.demonstration_id = demonstration_id
        self.excluded = excluded

    def applied_to(self, session: Session, clock: Callable[[], str]) -> Session:
        """The session with the game marked (or no longer marked) as left out."""
        return session.with_excluded(self.demonstration_id, self.excluded)


class InterviewAnswered(SessionEdit):
    """The closing interview's answers: stored only once they are saved (else the screen
    stays, with the answers still typed)."""

    def __init__(
        self, asker: Screen[Any], interview: Interview, then: SavedReply | None = None
    ) -> None:
        super().__init__(asker, then)
        self.interview = interview

    def applied_to(self, session: Session, clock: Callable[[], str]) -> Session:
        """The session with the answers."""
        return session.changed(interview=self.interview)


class SessionWriter:
    """The App's part that applies a `SessionEdit`, saves it off the event loop, replies."""

    def __init__(self, app: WumpusApp) -> None:
        self._app = app

    async def apply(self, edit: SessionEdit) -> None:
        """Carry out `edit` on the open session, then reply; a failed save is shown after
        the reply (which may change screens, and would otherwise close the dialog).

        An edit whose screen has left the stack is dropped: a session's screens leave with
        it, so the session open now may not be the one the edit was meant for.
        """
        app = self._app
        session = app.session
        if session is None or edit.asker not in app.screen_stack:
            return
        changed = edit.applied_to(session, app.clock)
        if edit.kept_unsaved:
            app.replace_session(changed)
            error = await self.save()
        else:
            error = await self.save(changed)
        if edit.then is not None:
            edit.then(error)
        if error is not None:
            app.show_error("Your work could not be saved", error)

    async def save(self, session: Session | None = None) -> str | None:
        """Save `session` (default: the open one) in a thread; None once it is on disk and
        the open one, else the failure in words (the open session is then as it was)."""
        from engine.session import SessionError

        current = self._app.current
        if current is None:
            return None  # nothing is open, so nothing is left unsaved
        try:
            await asyncio.to_thread(current.save, session)
        except (SessionError, OSError) as error:
            return str(error)
        return None
