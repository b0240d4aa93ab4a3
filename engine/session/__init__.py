"""Session files (DESIGN §10): typed models, atomic storage, the lock, migration and status.

`SessionStore` is the entry point: `create` / `open` give an `OpenSession` (locked) whose
`save()` writes atomically; `list()` shows every file and where it stands.
"""

from engine.session.errors import SessionError, SessionLockedError, SessionSaveError
from engine.session.ids import check_session_id, make_session_id
from engine.session.lock import SessionLock
from engine.session.migration import migrate
from engine.session.models import (
    INTERVIEW_QUESTIONS,
    SCHEMA_VERSION,
    Interview,
    LoopSettings,
    PipelineNotes,
    RoundRecord,
    Session,
    ShapValues,
    TrainingSettings,
    WorldSettings,
)
from engine.session.status import SessionStatus, session_status
from engine.session.storage import Storage
from engine.session.store import OpenSession, SessionEntry, SessionStore, default_sessions_dir

__all__ = [
    "INTERVIEW_QUESTIONS",
    "SCHEMA_VERSION",
    "Interview",
    "LoopSettings",
    "OpenSession",
    "PipelineNotes",
    "RoundRecord",
    "Session",
    "SessionEntry",
    "SessionError",
    "SessionLock",
    "SessionLockedError",
    "SessionSaveError",
    "SessionStatus",
    "SessionStore",
    "ShapValues",
    "Storage",
    "TrainingSettings",
    "WorldSettings",
    "check_session_id",
    "default_sessions_dir",
    "make_session_id",
    "migrate",
    "session_status",
]
