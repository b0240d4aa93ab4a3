"""`OpenSession`: a session held open by this process, its lock, its file; its one writer.

Apart from `store.py` (which creates and opens them) so each file holds one job.
"""

from __future__ import annotations

from pathlib import Path
from types import TracebackType
from typing import TYPE_CHECKING

from engine.session.lock import SessionLock
from engine.session.models import Session

if TYPE_CHECKING:
    from engine.session.store import SessionStore


class OpenSession:
    """A session held open by this process: its lock, its file, and the session itself.

    The app keeps one while the user works and calls `save(new_session)` after every
    demonstration and stage; `close()` (or leaving the `with` block) releases the lock.
    """

    def __init__(self, store: SessionStore, session: Session, path: Path, lock: SessionLock):
        self.store = store
        self.session = session
        self.path = path
        self.lock = lock

    def save(self, session: Session | None = None) -> Path:
        """Save `session` (default: the one held) atomically to the file, then hold it.

        The handle is the session's one writer: a new session (sessions are frozen) becomes
        `self.session` only once it is on disk, so a failed save leaves the last saved one.
        """
        session = self.session if session is None else session
        path = self.store.save(session, path=self.path)
        self.session = session
        return path

    def close(self) -> None:
        """Release the lock (idempotent); unsaved changes are not saved."""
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
