"""Issue 12, hostile files and folders: duplicate ids, writers racing, settings the world
refuses, a 5000-character folder, symlinked sessions, huge and sparse files, the theme file,
file names no terminal can print, stored explanations of a megabyte.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest
from fault_helpers import assert_clean_failure, run_cli, sample_bytes, snapshot
from textual.widgets import OptionList

from engine.file_limits import MAX_SESSION_FILE_BYTES
from engine.session import SessionError, SessionLockedError, SessionStore
from engine.session.errors import SessionSaveError
from engine.session.locked_save import LockedSaver
from tests.tui.conftest import build_app, saved_session
from wumpus_tui.theme import UISettings


def write_raw(folder: Path, name: str, raw: dict) -> Path:
    path = folder / name
    path.write_text(json.dumps(raw), encoding="utf-8")
    return path


# -- two files, one id --------------------------------------------------------------------


async def test_two_files_with_one_id_are_both_listed_and_each_opens(tmp_path: Path) -> None:
    folder = tmp_path / "sessions"
    folder.mkdir()
    session = saved_session(folder, "Dana", demonstrations=3)
    original = folder / f"{session.id}.json"
    backup = folder / f"{session.id}-backup.json"
    backup.write_bytes(original.read_bytes())
    for expected in (backup, original):
        app = build_app(folder)
        async with app.run_test(size=(120, 30)) as pilot:  # was: DuplicateID on every start
            await pilot.pause()
            listing = app.screen.query_one("#sessions", OptionList)
            options = [listing.get_option_at_index(i) for i in range(listing.option_count)]
            prompts = [str(option.prompt) for option in options]
            assert len(options) == 2, prompts
            assert any(backup.name in p for p in prompts) and any(
                original.name in p for p in prompts
            )
            index = next(i for i, p in enumerate(prompts) if f"file {expected.name};" in p)
            listing.focus()
            listing.highlighted = index
            await pilot.press("enter")
            await pilot.pause()
            assert app.current is not None and app.current.path == expected
            assert (
                await app.writer.save(app.session.changed(name=f"edited via {expected.name}"))
                is None
            )
        assert json.loads(expected.read_text())["name"] == f"edited via {expected.name}"
    result = run_cli("sessions", "--sessions-dir", str(folder))
    assert result.returncode == 0 and backup.stem in result.stdout, result.stderr


# -- writers ------------------------------------------------------------------------------


def test_an_experiment_style_writer_holds_the_lock(tmp_path: Path) -> None:
    store = SessionStore(tmp_path)
    session = store.new_session("Sim")
    saver = LockedSaver(store)
    saver(session)
    with pytest.raises(SessionLockedError):  # the app is told the file is in use
        SessionStore(tmp_path).open(session.id)
    saver.close()
    SessionStore(tmp_path).open(session.id).close()


def test_the_app_never_saves_over_content_it_did_not_load(tmp_path: Path) -> None:
    store = SessionStore(tmp_path)
    session = store.new_session("Shared")
    store.save(session)
    opened = store.open(session.id)
    other = SessionStore(tmp_path)  # another program (it ignored the lock)
    newer = other.load(session.id)
    newer = newer.changed(name="nine rounds of work")
    other.save(newer)
    before = snapshot(tmp_path)
    with pytest.raises(SessionSaveError, match="changed by another program"):
        opened.save(opened.session.changed(name="stale copy"))
    assert snapshot(tmp_path) == before
    opened.close()


def test_experiment_sessions_dir_writes_under_the_lock(tmp_path: Path) -> None:
    import fcntl

    from engine.session.lock import lock_path

    seen: list[bool] = []

    class Probe(LockedSaver):
        def __call__(self, session):  # type: ignore[no-untyped-def]
            path = super().__call__(session)
            fd = os.open(lock_path(path), os.O_RDWR)
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
                seen.append(False)
            except OSError:
                seen.append(True)  # held by the saver
            finally:
                os.close(fd)
            return path

    import engine.session.locked_save as module

    original = module.LockedSaver
    module.LockedSaver = Probe  # type: ignore[misc]
    try:
        from engine.loop.experiment import ExperimentSettings, run_experiment

        settings = ExperimentSettings(
            slips=(0.0,), seeds=(0,), rounds=0, episodes=20, sessions_dir=tmp_path
        )
        run_experiment(settings)
    finally:
        module.LockedSaver = original  # type: ignore[misc]
    assert seen and all(seen), seen


# -- settings the world refuses, folders no system accepts ---------------------------------


@pytest.mark.parametrize(
    "world", [{"map_name": "4x5"}, {"map_name": "65x65"}, {"monster_start": 5}]
)
def test_world_settings_the_world_refuses_are_one_plain_line(tmp_path: Path, world: dict) -> None:
    raw = json.loads(sample_bytes(4, 0))
    raw["world"].update(world)
    raw["demonstrations"] = []
    path = write_raw(tmp_path, "w.json", raw)
    line = assert_clean_failure(run_cli("--session", str(path)))
    assert "field world" in line, line


def test_a_5000_character_sessions_folder_is_one_plain_line(tmp_path: Path) -> None:
    folder = str(tmp_path / ("x" * 5000))
    for args in (("--sessions-dir", folder), ("sessions", "--sessions-dir", folder)):
        line = assert_clean_failure(run_cli(*args))
        assert "choose another folder" in line, line
    with pytest.raises(SessionError):
        SessionStore(folder)


async def test_the_home_screen_survives_a_folder_no_system_accepts(tmp_path: Path) -> None:
    app = build_app(tmp_path / ("y" * 5000))
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.pause()
        listing = app.screen.query_one("#sessions", OptionList)
        assert "cannot be read" in str(listing.get_option_at_index(0).prompt)


# -- symlinks -----------------------------------------------------------------------------


def test_saving_through_a_symlinked_session_path_keeps_the_link(tmp_path: Path) -> None:
    real = tmp_path / "data" / "real.json"
    real.parent.mkdir()
    real.write_bytes(sample_bytes(4, 1))
    link = tmp_path / "link.json"
    link.symlink_to(real)
    store = SessionStore(tmp_path / "sessions")
    with store.open(link) as opened:
        opened.save(opened.session.changed(name="saved through the link"))
    assert link.is_symlink() and os.readlink(link) == str(real)
    assert json.loads(real.read_text())["name"] == "saved through the link"


# -- size ---------------------------------------------------------------------------------


def test_a_sparse_3_gb_file_is_listed_as_too_large_and_refused(tmp_path: Path) -> None:
    folder = tmp_path / "sessions"
    folder.mkdir()
    big = folder / "big.json"
    with big.open("wb") as handle:
        handle.truncate(3 << 30)
    (folder / "over.json").write_bytes(b" " * (MAX_SESSION_FILE_BYTES + 1))
    result = run_cli("sessions", "--sessions-dir", str(folder))
    assert result.returncode == 0, result.stderr
    assert result.stdout.count("too large") == 2, result.stdout
    line = assert_clean_failure(run_cli("--session", str(big)))
    assert "too large: 3 GB" in line, line


async def test_a_stored_megabyte_explanation_is_shown_cut(tmp_path: Path) -> None:
    from textual.widgets import Markdown

    from wumpus_tui.screens.results import SHOWN_MARKDOWN_CHARS, ResultsScreen

    folder = tmp_path / "sessions"
    folder.mkdir()
    session = saved_session(folder, "Long", rounds=1)
    path = folder / f"{session.id}.json"
    raw = json.loads(path.read_text())
    raw["rounds"][0]["explanation"]["markdown"] = ("A line of text. " * 4 + "\n") * 17_000
    path.write_text(json.dumps(raw))
    app = build_app(folder, session=session.id)
    async with app.run_test(size=(100, 30)) as pilot:  # was: 19 s to show
        await pilot.pause()
        assert isinstance(app.screen, ResultsScreen)
        shown = app.screen.query_one("#explanation", Markdown).source
        assert len(shown) < SHOWN_MARKDOWN_CHARS + 200 and "the rest is" in shown


# -- the theme settings file and the log -----------------------------------------------------


def test_the_theme_file_gets_the_session_files_protections(tmp_path: Path) -> None:
    path = tmp_path / ".wumpus-tui-settings.json"
    victim = tmp_path / "victim.txt"
    victim.write_text("precious")
    tmp = path.with_name(path.name + ".tmp")
    tmp.symlink_to(victim)  # a planted link as the temporary file
    UISettings(theme="wumpus-high-contrast").save(path)
    assert victim.read_text() == "precious"
    tmp.unlink()
    os.mkfifo(tmp)  # a FIFO as the temporary file: must not block
    UISettings(theme="wumpus-high-contrast").save(path)
    tmp.unlink()
    os.mkfifo(path)  # a FIFO as the file: must not block
    assert UISettings.load(path).theme == "textual-dark"
    path.unlink()
    path.symlink_to("/dev/zero")  # was: MemoryError
    assert UISettings.load(path).theme == "textual-dark"
    path.unlink()
    UISettings(theme="wumpus-high-contrast").save(path)
    assert UISettings.load(path).theme == "wumpus-high-contrast"


def test_a_fifo_as_the_error_log_does_not_block(tmp_path: Path) -> None:
    from wumpus_tui.error_log import LOG_FOLDER, LOG_NAME, log_failure

    (tmp_path / LOG_FOLDER).mkdir(mode=0o700)
    os.mkfifo(tmp_path / LOG_FOLDER / LOG_NAME)
    assert "could not be written" in log_failure(tmp_path, "a traceback")


# -- printing -------------------------------------------------------------------------------


def test_sessions_prints_every_name_in_any_encoding(tmp_path: Path) -> None:
    folder = tmp_path / "sessions"
    folder.mkdir()
    saved_session(folder, "Ünïcødé ✓ — 日本", demonstrations=1)
    (folder / "later.json").write_bytes(b"{")
    os.close(os.open(os.fsencode(folder) + b"/caf\xe9-latin1.json", os.O_CREAT | os.O_WRONLY))
    for encoding in ("latin-1", "ascii", "utf-8"):
        result = run_cli("sessions", "--sessions-dir", str(folder), PYTHONIOENCODING=encoding)
        assert result.returncode == 0, result.stderr
        assert "Traceback" not in result.stderr
        assert "later.json" in result.stdout and "latin1.json" in result.stdout, result.stdout


def test_a_fifo_as_a_sessions_temporary_file_is_refused_not_waited_on(tmp_path: Path) -> None:
    """The session writer opens its temporary file as the theme file's is: a FIFO planted at
    `.<id>.json.tmp` fails the save with a clear error instead of blocking it for ever."""
    import threading

    from engine.session import Session, SessionSaveError, SessionStore

    store = SessionStore(tmp_path)
    session = Session(id="fifo-000001", name="fifo")
    store.save(session)
    before = (tmp_path / "fifo-000001.json").read_bytes()
    os.mkfifo(tmp_path / ".fifo-000001.json.tmp")
    outcome: list[BaseException | None] = []

    def save() -> None:
        try:
            store.save(session.model_copy(update={"name": "changed"}))
            outcome.append(None)
        except BaseException as error:
            outcome.append(error)

    worker = threading.Thread(target=save, daemon=True)
    worker.start()
    worker.join(timeout=10)
    assert outcome, "the save blocked on the FIFO"
    assert isinstance(outcome[0], SessionSaveError), outcome
    assert (tmp_path / "fifo-000001.json").read_bytes() == before
