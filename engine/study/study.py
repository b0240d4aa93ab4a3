"""`Study`: one study folder (DESIGN §15) — its settings, participants, codes and sessions.

```
study/
  study.toml          the settings (`StudySettings`)
  consent.md          what a participant agrees to (the researcher edits it)
  participants.json   the participants (`Participant`), under the study's lock
  attempts.json       recent wrong codes (the shared limit)
  study.log           the researcher's log of problems at the door
  sessions/P001.json  each participant's ordinary session file
```

Every change of a shared file (participants, the wrong-code count) re-reads it under the
study's lock (`StudyLock`) and writes it atomically, so adds, consent answers and doors in
several processes never lose each other's work; a file that cannot be read is never
overwritten.
"""

from __future__ import annotations

import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from engine.demonstrations import now_iso
from engine.session.errors import SessionError, SessionLockedError, SessionSaveError
from engine.session.storage import Storage, atomic_write
from engine.study.attempts import (
    ATTEMPTS_NAME,
    failures_bytes,
    read_failures,
    required_wait,
    wait_words,
)
from engine.study.codes import CodeKey, hash_matches
from engine.study.consent import CONSENT_NAME, consent_template, read_consent
from engine.study.errors import PARTICIPANT_TROUBLE, StudyError
from engine.study.participants import (
    NewParticipant,
    Participant,
    ParticipantsFile,
    balanced_conditions,
    new_participant,
    read_participants,
)
from engine.study.research_log import log_problem
from engine.study.settings import StudySettings, read_settings, settings_toml
from engine.study.study_lock import StudyLock

if TYPE_CHECKING:
    from engine.session import OpenSession, Session, SessionStore
    from engine.study.status import ParticipantStatus

SETTINGS_NAME = "study.toml"
PARTICIPANTS_NAME = "participants.json"
SESSIONS_NAME = "sessions"

MAX_ADD = 10_000
"""Most participants one add may make."""

WRONG_CODE = "That code does not open a session here. Check it and type it again."
"""What a wrong code is told: the same words whether or not anyone has that code."""
RIGHT_CODE = "Welcome."
"""What a right code is told."""
SESSION_ELSEWHERE = (
    "Your session is open in another window. Close it there, then type your code again."
)
"""What a participant is told when their session is already open somewhere."""


@dataclass(frozen=True)
class CodeCheck:
    """The outcome of a typed code.

    `participant` is the participant it opens (None: wrong, or not checked). `wait_seconds`
    > 0 means the code was NOT checked: the person must be told to wait that long (the
    shared wrong-code limit). `message` is plain words for the person, the same for every
    wrong code.
    """

    participant: Participant | None
    wait_seconds: float
    message: str


class Study:
    """A study folder opened (`Study.open`) or made (`Study.create`)."""

    def __init__(self, folder: Path, settings: StudySettings, *, storage: Storage | None = None):
        """Use `Study.open` or `Study.create`; `storage` is the seam tests inject faults in."""
        self.folder = Path(folder)
        self.settings = settings
        self.storage = storage or Storage()
        self._store: SessionStore | None = None

    # -- the folder ---------------------------------------------------------------------------

    @classmethod
    def create(
        cls, folder: Path, settings: StudySettings, *, storage: Storage | None = None
    ) -> Study:
        """Make a new study in `folder` (created if missing); `StudyError` if it holds one.

        Writes `participants.json` (empty), `consent.md` (a template, unless the researcher
        already put one there), `sessions/`, and `study.toml` last: a folder is a study once
        its settings are in place.
        """
        folder = Path(folder).expanduser()
        study = cls(folder, settings, storage=storage)
        for name in (SETTINGS_NAME, PARTICIPANTS_NAME):
            if (folder / name).exists() or (folder / name).is_symlink():
                raise StudyError(
                    f"the folder already holds a study ({name} is there); choose an empty folder",
                    path=folder / name,
                )
        try:
            study.storage.make_dirs(folder)
            study.storage.make_dirs(study.sessions_dir)
        except OSError as error:
            raise StudyError(
                f"the folder cannot be made ({error.strerror or error})", path=folder
            ) from error
        with study._locked():
            if (folder / SETTINGS_NAME).exists():
                raise StudyError("the folder already holds a study", path=folder / SETTINGS_NAME)
            study._write(
                folder / PARTICIPANTS_NAME, ParticipantsFile(code_key=CodeKey.new()).to_bytes()
            )
            consent = folder / CONSENT_NAME
            if not consent.exists():
                study._write(consent, consent_template(settings.title).encode("utf-8"))
            study._write(folder / SETTINGS_NAME, settings_toml(settings).encode("utf-8"))
        return study

    @classmethod
    def open(cls, folder: Path, *, storage: Storage | None = None) -> Study:
        """Open the study in `folder`: its settings and participants are read and checked.

        Raises `StudyError` naming the file and the problem; nothing is written.
        """
        folder = Path(folder).expanduser()
        if not folder.is_dir():
            raise StudyError(f"there is no study folder {folder}", path=folder)
        study = cls(folder, read_settings(folder / SETTINGS_NAME), storage=storage)
        read_participants(folder / PARTICIPANTS_NAME)
        return study

    @property
    def sessions_dir(self) -> Path:
        """The participants' session files: `<folder>/sessions`."""
        return self.folder / SESSIONS_NAME

    @property
    def store(self) -> SessionStore:
        """The `SessionStore` of the sessions folder (one per `Study`)."""
        if self._store is None:
            from engine.session import SessionStore

            self._store = SessionStore(self.sessions_dir, storage=self.storage)
        return self._store

    def consent_text(self) -> str:
        """The consent text as the researcher wrote it, with control characters removed."""
        return read_consent(self.folder / CONSENT_NAME)

    def participants(self) -> list[Participant]:
        """Every participant, in the order added (read from the file now)."""
        return list(read_participants(self.folder / PARTICIPANTS_NAME).participants)

    def participant(self, participant_id: str) -> Participant:
        """The participant with this id; `StudyError` if there is none."""
        for participant in self.participants():
            if participant.id == participant_id:
                return participant
        raise StudyError(f"there is no participant {participant_id!r} in this study")

    # -- adding, codes, consent ---------------------------------------------------------------

    def add_participants(self, n: int, condition: str | None = None) -> list[NewParticipant]:
        """Add `n` participants: balanced blocks, or all in `condition` (recorded 'chosen').

        Their codes are in the result only (shown once). Safe while others add or join: the
        file is re-read under the study's lock. ValueError for a bad `n` or condition.
        """
        if isinstance(n, bool) or not isinstance(n, int) or not 1 <= n <= MAX_ADD:
            raise ValueError(f"the number of participants must be 1 to {MAX_ADD}, got {n!r}")
        if condition is not None and condition not in self.settings.conditions:
            words = ", ".join(self.settings.conditions)
            raise ValueError(f"condition {condition!r} is not one of this study's: {words}")
        with self._locked():
            path = self.folder / PARTICIPANTS_NAME
            current = read_participants(path)
            existing = current.participants
            first = max((p.number for p in existing), default=0) + 1
            if condition is None:
                balanced = sum(p.assigned == "balanced" for p in existing)
                conditions = balanced_conditions(
                    self.settings.conditions, self.settings.seed, balanced, n
                )
                added = [
                    new_participant(first + i, c, "balanced", current.code_key)
                    for i, c in enumerate(conditions)
                ]
            else:
                added = [
                    new_participant(first + i, condition, "chosen", current.code_key)
                    for i in range(n)
                ]
            updated = current.with_participants((*existing, *(new.participant for new in added)))
            self._write(path, updated.to_bytes())
        return added

    def check_code(self, typed: str, *, now: float | None = None) -> CodeCheck:
        """Which participant `typed` opens, under the shared wrong-code limit.

        Under the study's lock: a try that must wait is refused unchecked; otherwise it is
        first counted as a failure (written before any hash is computed, so no try is ever
        checked without being counted, even if this process is killed), then compared in
        constant time against every participant, and taken off the count if it was right.
        A count that cannot be written (read-only or full folder) is a `StudyError` with a
        message for the participant: codes are not checked then.
        """
        now = time.time() if now is None else float(now)
        path = self.folder / ATTEMPTS_NAME
        with self._locked():
            failures, damaged = read_failures(path, now)
            if damaged:
                self._write_for_participant(path, failures_bytes(failures))
            wait = required_wait(failures, now)
            if wait > 0:
                return CodeCheck(None, wait, wait_words(wait))
            self._write_for_participant(path, failures_bytes([*failures, now]))
            try:
                current = read_participants(self.folder / PARTICIPANTS_NAME)
            except StudyError as error:
                raise self._door_error(str(error), PARTICIPANT_TROUBLE) from error
            stretched = current.code_key.stretch(typed)  # once, whoever it belongs to
            found: Participant | None = None
            for participant in current.participants:
                # Every participant is compared, found or not (the same work for every try).
                if hash_matches(stretched, participant.salt, participant.code_hash):
                    found = found or participant
            if found is None:
                return CodeCheck(None, 0.0, WRONG_CODE)
            self._write_for_participant(path, failures_bytes(failures))
        return CodeCheck(found, 0.0, RIGHT_CODE)

    def record_consent(self, participant_id: str, agreed: bool) -> Participant:
        """Store the participant's answer to the consent screen (and when); the updated
        participant. A declined consent stores only that fact: no session is made."""
        with self._locked():
            path = self.folder / PARTICIPANTS_NAME
            current = read_participants(path)
            found = [p for p in current.participants if p.id == participant_id]
            if not found:
                raise StudyError(f"there is no participant {participant_id!r} in this study")
            updated = found[0].model_copy(
                update={"consent": "agreed" if agreed else "declined", "consent_at": now_iso()}
            )
            updated = Participant.model_validate(updated.model_dump())
            participants = tuple(
                updated if p.id == participant_id else p for p in current.participants
            )
            self._write_for_participant(path, current.with_participants(participants).to_bytes())
        return updated

    # -- the participant's session --------------------------------------------------------------

    def open_participant_session(self, participant: Participant) -> OpenSession:
        """The participant's own session, `sessions/<id>.json`, opened and locked.

        Made on the first call in the participant's condition with the study's world, loop
        and explainer (named by the participant's id); opened where it stands after. Only
        for a participant who agreed to the consent. Raises `StudyError` whose message is for
        the participant (plain words); the details go to the researcher's log.
        """
        from engine.session import OpenSession, Session, SessionLock

        current = self.participant(participant.id)
        if current.consent != "agreed":
            raise self._door_error(
                f"{current.id}: a session was asked for before consent (it is {current.consent})",
                "Your session opens after you agree to take part.",
            )
        store = self.store
        path = store.path_for(current.id)
        try:
            if path.exists() or path.is_symlink():
                return store.open(current.id)
            store.make_folder()
            lock = SessionLock(path, current.id).acquire()
            try:
                if path.exists():  # made by another door between the two checks
                    return OpenSession(store, store.load(path), path, lock)
                settings = self.settings
                session = Session(
                    id=current.id,
                    name=current.id,
                    condition=current.condition,
                    explainer=settings.explainer,
                    world=settings.world,
                    loop=settings.loop,
                )
                store.save(session, path=path)
                return OpenSession(store, session, path, lock)
            except BaseException:
                lock.release()
                raise
        except SessionLockedError as error:
            raise self._door_error(f"{current.id}: {error}", SESSION_ELSEWHERE) from error
        except SessionSaveError as error:
            raise self._door_error(f"{current.id}: {error}", PARTICIPANT_TROUBLE) from error
        except SessionError as error:
            raise self._door_error(f"{current.id}: {error}", PARTICIPANT_TROUBLE) from error

    def is_done(self, session: Session) -> bool:
        """True when the participant has nothing left to do: the session finished (a round
        chose 'finish': at the study's last round it is the only choice) and its closing
        questions were saved. The door then shows the farewell."""
        from engine.study.status import session_done

        return session_done(session)

    def rounds_left(self, session: Session) -> int:
        """Corrective rounds the participant may still ask for after the current round
        (0 at the study's last round: the results offer 'finish' only)."""
        from engine.session import session_status

        status = session_status(session)
        if status.phase == "finished":
            return 0
        return max(0, self.settings.max_rounds - status.round)

    def status(self, *, workers: int = 2) -> list[ParticipantStatus]:
        """Where every participant stands (`engine.study.status`; a large study's files
        are read by `workers` processes)."""
        from engine.study.status import study_status

        return study_status(self, workers=workers)

    # -- files --------------------------------------------------------------------------------

    @contextmanager
    def _locked(self) -> Iterator[None]:
        """Hold the study's lock."""
        with StudyLock(self.folder):
            yield

    def _write(self, path: Path, data: bytes) -> None:
        """Write a study file atomically (mode 0600); `StudyError` saying what failed."""
        try:
            atomic_write(self.storage, path, data)
        except SessionSaveError as error:
            raise StudyError(f"was not written: {error}", path=path) from error

    def _write_for_participant(self, path: Path, data: bytes) -> None:
        """`_write` at the door: a failure is told to the participant in plain words and
        logged with its details for the researcher."""
        try:
            self._write(path, data)
        except StudyError as error:
            raise self._door_error(str(error), PARTICIPANT_TROUBLE) from error

    def _door_error(self, details: str, message: str) -> StudyError:
        """A `StudyError` for a participant (`message`), `details` logged for the researcher."""
        log_problem(self.folder, details)
        return StudyError(details, message=message, details=details)
