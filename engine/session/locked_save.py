"""`LockedSaver`: the save callable of a writer that holds no `OpenSession` (headless runs).

Why (issue 12): `experiment --sessions-dir` wrote its files without the session lock, and an
app that opened one meanwhile saved its older copy over nine rounds of results. Every writer
takes the lock: this one takes it at its first save of a session and holds it until it is
closed (or dropped), so an app opening the file is told it is in use.
"""

from __future__ import annotations

from pathlib import Path

from engine.session.lock import SessionLock
from engine.session.models import Session
from engine.session.store import SessionStore


class LockedSaver:
    """`saver(session)` saves to `<folder>/<id>.json` under that session's lock."""

    def __init__(self, store: SessionStore) -> None:
        self.store = store
        self._locks: dict[str, SessionLock] = {}

    def __call__(self, session: Session) -> Path:
        """Lock the session's file (first time only; `SessionLockedError` if another process
        holds it) and save `session` atomically."""
        lock = self._locks.get(session.id)
        if lock is None:
            lock = SessionLock(self.store.path_for(session.id), session.id)
            self.store.make_folder()
            lock.acquire()
            self._locks[session.id] = lock
        return self.store.save(session, path=self.store.path_for(session.id))

    def close(self) -> None:
        """Release every lock taken and remove its lock file (idempotent): a headless run is
        done with its sessions, and empty `.lock` files must not pile up in the folder."""
        locks, self._locks = self._locks, {}
        for lock in locks.values():
            lock.release(remove=True)

    def __del__(self) -> None:
        """Release the locks when the saver is dropped (the end of a simulated session)."""
        self.close()
