"""The sessions folder and the one session open in it: open, create, copy an example, save.

Textual-free (frogmouth's `data/` habit), so its rules are tested without a terminal. Sessions
are immutable values: a change is a new `Session`, and the workspace is its one writer. Two
ways to take a new value: `save(session)` writes it and makes it the open one only once it is
on disk (a failed save changes nothing, so nothing has to be undone), `replace(session)` makes
it the open one at once and leaves the write to the next save (a finished game is kept in
memory even when the disk is full, and the quit's save writes it).
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from engine.session import OpenSession, Session, SessionStore

# engine modules are imported inside the methods (the app's first frame must not wait).


class Workspace:
    """The sessions store and the open session (its lock and file); None until one is open."""

    def __init__(
        self, folder: Path | None, *, store: SessionStore | None = None, clock: Callable[[], str]
    ) -> None:
        """`folder` None is the default sessions folder; `store` replaces it (tests)."""
        self.folder = folder
        self.clock = clock
        self._store = store
        self.current: OpenSession | None = None
        """The open session: its lock, its file, and the session as last saved or replaced."""

    @property
    def store(self) -> SessionStore:
        """The sessions folder (built on first use, after the first frame)."""
        if self._store is None:
            from engine.session import SessionStore

            self._store = SessionStore(self.folder)
        return self._store

    @property
    def session(self) -> Session | None:
        """The open session (None when none is open)."""
        return self.current.session if self.current is not None else None

    def open(self, reference: str | Path) -> Session:
        """Lock and load a session (an id or a path); raises `SessionError`."""
        self.close()
        self.current = self.store.open(reference)
        return self.current.session

    def adopt(self, current: OpenSession) -> Session:
        """Make a session opened (and locked) elsewhere the open one, e.g. a study
        participant's, which the study creates and opens."""
        self.close()
        self.current = current
        return current.session

    def create(self, name: str, **fields: Any) -> Session:
        """Create, lock and save a new session stamped with the clock; raises `SessionError`
        or `ValueError` (the session stays open if only the stamp could not be written)."""
        self.close()
        self.current = self.store.create(name, **fields)
        created = self.current.session.changed(created_at=self.clock())
        self.replace(created)
        self.save()
        return created

    def copy_example(self, path: Path) -> Path:
        """Copy an example session into the sessions folder under a fresh id; the copy's path.

        The example is read through a store of its own (loading it through ours would make
        ours save back to the example). Raises `SessionError` or `OSError`.
        """
        from engine.session import SessionStore, make_session_id

        example = SessionStore(path.parent).load(path)
        name = self.copy_name(example.name)
        copy = example.changed(id=make_session_id(name), name=name)
        return self.store.save(copy, path=self.store.path_for(copy.id))

    def copy_name(self, name: str) -> str:
        """`name (copy N)`: each copy of an example reads apart in the list of sessions."""
        taken = {entry.name for entry in self.store.list() if entry.ok}
        number = 1
        while f"{name} (copy {number})" in taken:
            number += 1
        return f"{name} (copy {number})"

    def replace(self, session: Session) -> None:
        """Make `session` the open one without writing it (the next `save` does)."""
        if self.current is None:
            raise RuntimeError("no session is open")
        self.current.session = session  # the writer's handle: the one place it changes

    def save(self, session: Session | None = None) -> Path:
        """Write `session` (default: the open one) and make it the open one once it is on
        disk; raises `SessionError` or `OSError`, leaving the open session as it was."""
        if self.current is None:
            raise RuntimeError("no session is open")
        return self.current.save(session)

    def close(self) -> None:
        """Release the open session's lock (nothing is saved)."""
        if self.current is not None:
            self.current.close()
            self.current = None
