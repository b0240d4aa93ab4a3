"""`SessionStore`: the sessions folder — create, open (locked), save atomically, load, list.

The TUI, the CLI and headless experiments all reach session files through this one class, so
the rules of DESIGN §10 (atomic writes, one process per session, bad files never overwritten,
ids that cannot escape the folder) hold everywhere.
"""

from __future__ import annotations

import contextlib
import os
import threading
from dataclasses import dataclass
from pathlib import Path

from engine.explanation.types import Backend
from engine.file_limits import FileTooLarge
from engine.session.codec import decode_session, encode_session
from engine.session.errors import SessionError, SessionSaveError, printable
from engine.session.ids import check_session_id, clean_name, is_session_id, make_session_id
from engine.session.lock import SessionLock
from engine.session.models import Condition, LoopSettings, Session, WorldSettings
from engine.session.open_session import OpenSession
from engine.session.paths import check_folder_name, real_file
from engine.session.status import SessionStatus, session_status
from engine.session.storage import Storage, atomic_write, temporary_path

SESSIONS_DIR_ENV = "WUMPUS_TUI_SESSIONS_DIR"
"""Environment variable that overrides the default sessions folder."""


def _looks_like_path(text: str) -> bool:
    """True for text that names a file rather than an id ('/x/y.json', 'a.json', '~/s')."""
    return os.sep in text or "/" in text or text.endswith(".json") or text.startswith("~")


def default_sessions_dir() -> Path:
    """The sessions folder: `$WUMPUS_TUI_SESSIONS_DIR`, else the user data dir + 'sessions'."""
    override = os.environ.get(SESSIONS_DIR_ENV)
    if override:
        return Path(override).expanduser()
    from platformdirs import user_data_dir

    return Path(user_data_dir("wumpus-tui", appauthor=False)) / "sessions"


@dataclass(frozen=True)
class SessionEntry:
    """One file of a listing: a readable session with its status, or the reason it is not.

    For an unreadable file `id` and `status` are None, `name` is the file name and `error`
    says what is wrong with it.
    """

    path: Path
    name: str
    id: str | None = None
    status: SessionStatus | None = None
    error: str | None = None
    modified: float = 0.0

    @property
    def ok(self) -> bool:
        """True if the file holds a valid session."""
        return self.error is None


class SessionStore:
    """The session files of one folder, plus explicit paths given on the command line.

    A session loaded from a path is saved back to that path; everything else lives in
    `<folder>/<id>.json`. Safe to use from several threads of one process.
    """

    def __init__(self, folder: Path | str | None = None, *, storage: Storage | None = None):
        self.folder = Path(folder).expanduser() if folder is not None else default_sessions_dir()
        check_folder_name(self.folder)
        self.storage = storage or Storage()
        self._origins: dict[str, Path] = {}
        self._trusted: set[Path] = set()
        self._save_lock = threading.Lock()
        self._listed: dict[str, tuple[tuple[int, int, int], SessionEntry]] = {}
        self._seen: dict[Path, tuple[int, int, int] | None] = {}

    # -- paths -------------------------------------------------------------------------------

    def path_for(self, session_id: str) -> Path:
        """`<folder>/<id>.json` for a well-formed id; SessionError for anything else."""
        check_session_id(session_id)
        path = self.folder / f"{session_id}.json"
        if path.parent != self.folder:  # cannot happen with a checked id; belt and braces
            raise SessionError(f"{session_id!r} would leave the sessions folder")
        return path

    def resolve(self, reference: str | Path) -> Path:
        """The file a command-line `--session ID|PATH` names (an id first, then a path).

        Only for references the user gave as a path on purpose: ids typed in the app go
        through `load(id)` / `open(id)`, which never leave the folder.
        """
        text = str(reference)
        if isinstance(reference, str) and is_session_id(text):
            path = self.path_for(text)
            if path.is_file():
                return path
        try:
            candidate = Path(text).expanduser()
            if candidate.is_file():
                return candidate
        except (OSError, ValueError):
            pass
        if isinstance(reference, str) and is_session_id(text):
            raise SessionError(f"there is no session {text!r} in the folder {self.folder}")
        raise SessionError("there is no such session file", path=text)

    def _target(self, reference: str | Path) -> Path:
        """A `str` is an id inside the folder; a `Path` is an explicit file.

        A string that looks like a path is refused with the way to load it (`Path(...)`), not
        taken as one: ids come from what people type in the app (a participant's among them),
        and a typed id must never reach a file outside the sessions folder.
        """
        if isinstance(reference, Path):
            return real_file(reference.expanduser())
        if (
            isinstance(reference, str)
            and not is_session_id(reference)
            and _looks_like_path(reference)
        ):
            shown = repr(reference) if len(reference) <= 60 else repr(reference[:57] + "...")
            raise SessionError(
                f"{printable(shown)} is not a session id; to load a session file by its path, "
                f"pass a Path: store.load(Path({printable(shown)}))"
            )
        return self.path_for(reference)

    # -- create, load, save ------------------------------------------------------------------

    def new_session(
        self,
        name: str,
        *,
        condition: Condition = "explained",
        explainer: Backend = "offline",
        world: WorldSettings | None = None,
        loop: LoopSettings | None = None,
    ) -> Session:
        """A new, empty session with a fresh id not used in the folder (not yet saved)."""
        name = clean_name(name)
        session_id = make_session_id(name)
        while self.path_for(session_id).exists():
            session_id = make_session_id(name)
        return Session(
            id=session_id,
            name=name,
            condition=condition,
            explainer=explainer,
            world=world or WorldSettings(),
            loop=loop or LoopSettings(),
        )

    def load(self, reference: str | Path) -> Session:
        """Read and validate a session: a `str` is an id in the folder, a `Path` any file.

        Raises `SessionError` naming the file and the problem; the file is not touched.
        """
        path = self._target(reference)
        try:
            data = self.storage.read_bytes(path)
        except FileNotFoundError as error:
            if isinstance(reference, str):
                raise SessionError(
                    f"there is no session {reference!r} in the folder {self.folder}"
                ) from error
            raise SessionError("there is no such file", path=path) from error
        except OSError as error:
            raise SessionError(
                f"the file cannot be read ({error.strerror or error})", path=path
            ) from error
        session = decode_session(data, path)
        with self._save_lock:
            self._origins[session.id] = path
            self._trusted.add(path.resolve())
            self._seen[path.resolve()] = self._signature(path)
        return session

    def save(self, session: Session, path: Path | None = None) -> Path:
        """Write `session` atomically (mode 0600) and return the file's path.

        The file is `path` if given, else where the session was loaded from, else
        `<folder>/<id>.json`. An existing file this store did not load or write is replaced
        only if it holds the same session: a file that cannot be read is never overwritten.
        """
        with self._save_lock:
            target = path or self._origins.get(session.id) or self.path_for(session.id)
            target = real_file(target)  # issue 12: saving through a symlink keeps the link
            data = encode_session(session, target)
            if target.parent == self.folder:
                self.make_folder()
            resolved = target.resolve()
            if resolved not in self._trusted and target.exists():
                self._check_overwrite(session, target)
            self._check_unchanged(resolved, target)
            try:
                atomic_write(self.storage, target, data)
            except SessionSaveError:
                if self._holds(target, data):  # renamed, then the folder fsync failed
                    self._seen[resolved] = self._signature(target)
                raise
            self._origins[session.id] = target
            self._trusted.add(resolved)
            self._seen[resolved] = self._signature(target)
            return target

    def _holds(self, path: Path, data: bytes) -> bool:
        """True if `path` can be read and holds exactly `data`."""
        try:
            return self.storage.read_bytes(path) == data
        except OSError:
            return False

    def _signature(self, path: Path) -> tuple[int, int, int] | None:
        """The file's `Storage.signature`, or None if it cannot be read."""
        try:
            return self.storage.signature(path)
        except OSError:
            return None

    def _check_unchanged(self, resolved: Path, target: Path) -> None:
        """Refuse to save over a file that changed on disk since this store read or wrote it.

        Why (issue 12): the app saved over a running experiment's file it had opened (9
        rounds became 1); what another process wrote must never be replaced unseen.
        """
        seen = self._seen.get(resolved)
        if seen is None:
            return
        now = self._signature(target)
        if now is not None and now != seen:
            raise SessionSaveError(
                "the file changed on disk",
                path=target,
                message=(
                    f"Not saved: {printable(str(target))} was changed by another program since "
                    "it was opened here, so it was left as it is. Open it again to see the "
                    "newer content."
                ),
            )

    def make_folder(self) -> None:
        """Create the sessions folder if needed; a failure is a `SessionSaveError` (issue 7).

        Why: a raw OSError from a read-only or full disk escaped `create`, and callers
        handle session errors only.
        """
        try:
            self.storage.make_dirs(self.folder)
        except OSError as error:
            raise SessionSaveError(
                "the sessions folder cannot be created",
                path=self.folder,
                message=(
                    f"Could not create the sessions folder {self.folder} "
                    f"({error.strerror or error}). Nothing was saved."
                ),
            ) from error

    def _check_overwrite(self, session: Session, target: Path) -> None:
        """Refuse to replace a file that is unreadable or holds another session."""
        try:
            existing = decode_session(self.storage.read_bytes(target), target)
        except (SessionError, OSError) as error:
            reason = error.problem if isinstance(error, SessionError) else str(error)
            raise SessionSaveError(
                "the existing file cannot be read",
                path=target,
                message=(
                    f"Not saved: {target} already exists and cannot be read ({reason}), so it "
                    "was left as it is. Move it away or repair it, then save again."
                ),
            ) from error
        if existing.id != session.id:
            raise SessionSaveError(
                "the file holds another session",
                path=target,
                message=(
                    f"Not saved: {target} holds another session ({existing.id!r}), "
                    f"not {session.id!r}; it was left as it is."
                ),
            )

    # -- open (locked) -----------------------------------------------------------------------

    def open(self, reference: str | Path) -> OpenSession:
        """Lock and load a session for editing (`SessionLockedError` if another holds it).

        A `str` is an id in the folder, a `Path` an explicit file, saved back where it is.
        """
        path = self._target(reference)
        if not path.is_file():
            self.load(reference)  # raises the "no such session" error
        lock = SessionLock(path).acquire()
        try:
            with contextlib.suppress(OSError):
                self.storage.remove(temporary_path(path))  # a killed save's leftover: ours now
            session = self.load(path)
        except BaseException:
            lock.release()
            raise
        return OpenSession(self, session, path, lock)

    def create(
        self,
        name: str,
        *,
        condition: Condition = "explained",
        explainer: Backend = "offline",
        world: WorldSettings | None = None,
        loop: LoopSettings | None = None,
    ) -> OpenSession:
        """Make a new session (as `new_session`), lock it and save it: ready for the user."""
        session = self.new_session(
            name, condition=condition, explainer=explainer, world=world, loop=loop
        )
        path = self.path_for(session.id)
        self.make_folder()
        lock = SessionLock(path, session.id).acquire()
        try:
            self.save(session, path=path)
        except BaseException:
            lock.release()
            raise
        return OpenSession(self, session, path, lock)

    # -- listing -----------------------------------------------------------------------------

    def list(self) -> list[SessionEntry]:
        """Every `*.json` of the folder, newest first; bad files give an error entry.

        Hidden files (the temporary `.<id>.json.tmp`) and lock files are skipped, and one bad
        file never stops the listing. A file unchanged since this store last listed it (same
        modification time, size and inode: `Storage.signature`) is not decoded again: the
        home screen lists the folder every time the user comes back to it, and a study's
        folder holds hundreds of sessions.
        """
        entries: list[SessionEntry] = []
        listed: dict[str, tuple[tuple[int, int, int], SessionEntry]] = {}
        for name in self.storage.list_names(self.folder):
            if name.startswith(".") or not name.endswith(".json"):
                continue
            path = self.folder / name
            try:
                signature: tuple[int, int, int] | None = self.storage.signature(path)
            except OSError:
                signature = None
            modified = signature[0] / 1e9 if signature is not None else 0.0
            cached = self._listed.get(name)
            if cached is not None and signature is not None and cached[0] == signature:
                entry, keep = cached[1], True
            else:
                entry, keep = self._entry(path, name, modified)
            if keep and signature is not None:
                listed[name] = (signature, entry)
            entries.append(entry)
        self._listed = listed
        entries.sort(key=lambda entry: (-entry.modified, entry.path.name))
        return entries

    def _entry(self, path: Path, name: str, modified: float) -> tuple[SessionEntry, bool]:
        """The listing entry of one file, and whether it may be reused while the file's
        `Storage.signature` stays the same (not when reading failed: a permission can be
        fixed without touching the file)."""
        try:
            session = decode_session(self.storage.read_bytes(path), path)
        except FileTooLarge as error:  # issue 12: refused from its size, before reading
            return SessionEntry(path, name, error=error.strerror, modified=modified), True
        except SessionError as error:
            reason = f"{error.field}: {error.problem}" if error.field else error.problem
            return SessionEntry(path, name, error=reason, modified=modified), True
        except OSError as error:
            reason = f"the file cannot be read ({error.strerror or error})"
            return SessionEntry(path, name, error=reason, modified=modified), False
        status = session_status(session)
        entry = SessionEntry(path, session.name, id=session.id, status=status, modified=modified)
        return entry, True
