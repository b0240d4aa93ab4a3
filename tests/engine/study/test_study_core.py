"""A study folder (DESIGN §15): made once, opened, participants added, codes, consent, sessions."""

from __future__ import annotations

import errno
import os
import subprocess
import tomllib
from pathlib import Path

import pytest
from study_helpers import small_settings

from engine.study import Study, StudyError, StudySettings, normalise_code
from engine.study.codes import (
    CODE_ALPHABET,
    SCRYPT_N,
    CodeKey,
    hash_matches,
    new_salt,
    participant_hash,
)
from engine.study.participants import read_participants
from engine.study.settings import settings_toml


def test_create_writes_the_folder_and_open_reads_it_back(study: Study) -> None:
    folder = study.folder
    assert sorted(p.name for p in folder.iterdir() if p.name != "study.lock") == [
        "consent.md",
        "participants.json",
        "sessions",
        "study.toml",
    ]
    again = Study.open(folder)
    assert again.settings == study.settings
    assert again.participants() == []
    assert "Press Enter if you agree" in again.consent_text()
    assert again.sessions_dir == folder / "sessions"
    assert again.store.folder == folder / "sessions"


def test_create_refuses_a_folder_that_holds_a_study(study: Study) -> None:
    before = (study.folder / "study.toml").read_bytes()
    with pytest.raises(StudyError, match="already holds a study"):
        Study.create(study.folder, StudySettings(title="Other"))
    assert (study.folder / "study.toml").read_bytes() == before


def test_settings_round_trip_through_toml_with_hostile_title() -> None:
    settings = small_settings(title='Tea "time" \\ \x1b[2J\u202e ok\tnow\x7f')
    assert "\x1b" not in settings.title and "\u202e" not in settings.title
    text = settings_toml(settings)
    assert StudySettings.model_validate(tomllib.loads(text)) == settings


@pytest.mark.parametrize(
    ("fields", "words"),
    [
        ({"conditions": ()}, "at least one condition"),
        ({"conditions": ("none", "none")}, "repeated"),
        ({"conditions": ("shap",)}, "conditions"),
        ({"max_rounds": -1}, "max_rounds"),
        ({"seed": -2}, "seed"),
        ({"title": "   "}, "empty"),
    ],
)
def test_bad_settings_are_refused_naming_the_field(fields: dict, words: str) -> None:
    with pytest.raises(ValueError, match=words):
        StudySettings(**fields)


def test_codes_look_right_and_only_their_hash_is_stored(study: Study) -> None:
    added = study.add_participants(5)
    for new in added:
        code = new.code
        assert len(code) == 9 and code[4] == "-"
        assert set(code.replace("-", "")) <= set(CODE_ALPHABET)
        assert not set(code) & set("0O1IL")
    assert len({new.code for new in added}) == 5
    # The folder never holds a code in clear, in any form people could type it.
    for path in study.folder.rglob("*"):
        if path.is_file():
            data = path.read_bytes().upper()
            for new in added:
                for form in (new.code, new.code.replace("-", ""), new.code.lower()):
                    assert form.upper().encode() not in data, path


def test_normalise_code_ignores_case_spaces_and_dashes() -> None:
    assert normalise_code(" abcd - efgh ") == "ABCDEFGH"
    assert normalise_code("ab cd\tef–gh") == "ABCDEFGH"
    key = CodeKey(salt=new_salt(), n=16, r=8, p=1)
    salt = new_salt()
    stored = participant_hash(key.stretch("ABCD-EFGH"), salt)
    assert hash_matches(key.stretch("abcd efgh"), salt, stored)
    assert not hash_matches(key.stretch("ABCD-EFGJ"), salt, stored)
    assert not hash_matches(key.stretch("ABCD-EFGH"), new_salt(), stored)  # salted


def test_a_new_study_uses_the_real_cost(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr("engine.study.codes.SCRYPT_N", SCRYPT_N)
    study = Study.create(tmp_path / "s", small_settings())
    key = read_participants(study.folder / "participants.json").code_key
    assert (key.n, key.r, key.p) == (2**13, 8, 1)
    new = study.add_participants(1)[0]
    assert study.check_code(new.code).participant == new.participant


def test_check_code_finds_its_participant_and_nothing_else(study: Study) -> None:
    added = study.add_participants(4)
    for new in added:
        found = study.check_code(new.code.lower().replace("-", " "), now=1000.0)
        assert found.participant == new.participant and found.wait_seconds == 0
    wrong = study.check_code("ZZZZ-ZZZZ", now=1000.0)
    malformed = study.check_code("hello", now=1000.0)
    assert wrong.participant is None and malformed.participant is None
    assert wrong.message == malformed.message  # never says whether anybody has a code


def test_consent_declined_stores_only_that_fact(study: Study) -> None:
    new = study.add_participants(1)[0]
    declined = study.record_consent(new.participant.id, agreed=False)
    assert declined.consent == "declined" and declined.consent_at is not None
    assert study.participants() == [declined]
    with pytest.raises(StudyError) as raised:
        study.open_participant_session(declined)
    assert "agree" in str(raised.value)
    assert list(study.sessions_dir.glob("*.json")) == []


def test_the_participants_session_is_made_once_then_resumed(study: Study) -> None:
    new = study.add_participants(1, condition="shap-only")[0]
    assert new.participant.assigned == "chosen"
    agreed = study.record_consent(new.participant.id, agreed=True)
    opened = study.open_participant_session(agreed)
    try:
        session = opened.session
        assert opened.path == study.sessions_dir / f"{agreed.id}.json"
        assert (session.id, session.name, session.condition) == (agreed.id, agreed.id, "shap-only")
        assert (session.world, session.loop) == (study.settings.world, study.settings.loop)
        assert session.explainer == study.settings.explainer
        with pytest.raises(StudyError) as raised:  # open in another window: refused, plainly
            study.open_participant_session(agreed)
        assert "another window" in str(raised.value)
        assert str(study.folder) not in str(raised.value)
    finally:
        opened.close()
    again = study.open_participant_session(agreed)
    try:
        assert again.session == session
    finally:
        again.close()
    assert not study.is_done(session)
    assert study.rounds_left(session) == study.settings.max_rounds


def test_an_unreadable_session_gives_the_participant_plain_words(study: Study) -> None:
    new = study.add_participants(1)[0]
    agreed = study.record_consent(new.participant.id, agreed=True)
    (study.sessions_dir / f"{agreed.id}.json").write_text("{ not json")
    with pytest.raises(StudyError) as raised:
        study.open_participant_session(agreed)
    message = str(raised.value)
    assert "tell the researcher" in message and "json" not in message.lower()
    assert raised.value.details is not None and "P001" in raised.value.details
    log = (study.folder / "study.log").read_text()
    assert "P001" in log and "sessions" in log
    assert (study.sessions_dir / f"{agreed.id}.json").read_text() == "{ not json"


@pytest.mark.parametrize("name", ["study.toml", "participants.json"])
@pytest.mark.parametrize("content", [b"\xff\xfe garbage", b"[[[", b'{"schema_version": 9}'])
def test_a_corrupt_study_file_is_named_and_never_overwritten(
    study: Study, name: str, content: bytes
) -> None:
    path = study.folder / name
    path.write_bytes(content)
    with pytest.raises(StudyError) as raised:
        Study.open(study.folder)
    assert name in str(raised.value)
    with pytest.raises(StudyError):
        study.add_participants(1) if name == "participants.json" else Study.open(study.folder)
    assert path.read_bytes() == content


@pytest.mark.parametrize(
    ("code", "words"),
    [(errno.ENOSPC, "disk is full"), (errno.EROFS, "read-only"), (errno.EACCES, "Permission")],
)
def test_a_full_or_read_only_folder_leaves_every_file_as_it_was(
    study: Study, code: int, words: str
) -> None:
    from engine.session.storage import Storage

    new = study.add_participants(2)[0]
    before = {p.name: p.read_bytes() for p in study.folder.iterdir() if p.is_file()}

    class Refusing(Storage):
        def write_new(self, path: Path, data: bytes) -> None:
            raise OSError(code, os.strerror(code), str(path))

    refusing = Study.open(study.folder, storage=Refusing())
    with pytest.raises(StudyError, match=words):
        refusing.add_participants(3)
    # At the door, the participant reads plain words; the count could not be written, so
    # the code was not checked at all (not even the right one), and consent is not stored.
    for attempt in (
        lambda: refusing.check_code(new.code),
        lambda: refusing.record_consent(new.participant.id, True),
    ):
        with pytest.raises(StudyError) as raised:
            attempt()
        assert "tell the researcher" in str(raised.value) and "/" not in str(raised.value)
    after = {p.name: p.read_bytes() for p in study.folder.iterdir() if p.is_file()}
    assert {k: v for k, v in after.items() if k != "study.log"} == before
    assert words.lower() in (study.folder / "study.log").read_text().lower()


def test_two_adds_at_once_lose_nobody(tmp_path: Path) -> None:
    study = Study.create(tmp_path / "s", small_settings())
    script = (
        "import sys; from pathlib import Path; from engine.study import Study; "
        "s = Study.open(Path(sys.argv[1])); "
        "[s.add_participants(1) for _ in range(6)]"
    )
    env = {**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[3])}
    runs = [
        subprocess.Popen(["python", "-c", script, str(study.folder)], env=env) for _ in range(2)
    ]
    assert [run.wait(timeout=120) for run in runs] == [0, 0]
    ids = [p.id for p in study.participants()]
    assert ids == [f"P{n:03d}" for n in range(1, 13)]


def test_hostile_consent_text_is_kept_as_text_without_controls(study: Study) -> None:
    hostile = "# Consent\n\x1b]0;owned\x07Read \x1b[2Jthis\u202e. [x](http://e) <b>\xff</b>\r\nok"
    (study.folder / "consent.md").write_bytes(hostile.encode("utf-8") + b"\xff")
    text = study.consent_text()
    assert "\x1b" not in text and "\x07" not in text and "\u202e" not in text
    assert "[x](http://e) <b>" in text  # the markdown as written: the door shows it as text
    assert text.endswith("ok\ufffd")
