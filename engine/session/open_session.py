"""`OpenSession`: a session held open by this process, its lock, its file; its one writer.

Apart from `store.py` (which creates and opens them) so each file holds one job.
"""

from __future__ import annotations

import threading
from pathlib import Path
from types import TracebackType
from typing import TYPE_CHECKING

from engine.session.errors import SessionSaveError
from engine.session.lock import SessionLock
from engine.session.models import Session

if TYPE_CHECKING:
    from engine.session.store import SessionStore


class OpenSession:
    """A session held open by this process: its lock, its file, and the session itself.

    The app keeps one while the user works and calls `save(new_session)` after every
    demonstration and stage; `close()` (or leaving the `with` block) releases the lock.
    Safe to save from a thread: a save and the close never overlap, and a closed handle never
    writes (its lock may belong to another program by then).
    """

    def __init__(self, store: SessionStore, session: Session, path: Path, lock: SessionLock):
        self.store = store
        self.session = session
        self.path = path
        self.lock = lock
        self._writing = threading.Lock()
        self._closed = False

    def save(self, session: Session | None = None) -> Path:
        """Save `session` (default: the one held) atomically to the file, then hold it.

        The handle is the session's one writer: a new session (sessions are frozen) becomes
        `self.session` only once it is on disk, so a failed save leaves the last saved one.
        """
        with self._writing:
            if self._closed:
                raise SessionSaveError(
                    "the session was closed before this save",
                    path=self.path,
                    message="Not saved: the session was closed first.",
                )
            session = self.session if session is None else session
            path = self.store.save(session, path=self.path)
            self.session = session
            return path

    @property
    def closed(self) -> bool:
        """True once `close()` was called (nothing is written through this handle after)."""
        return self._closed

    def close(self) -> None:
        """Release the lock (idempotent; waits for a save in progress); unsaved changes are
        not saved."""
        with self._writing:
            self._closed = True
            self.lock.release()

    def __enter__(self) -> OpenSession:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()
