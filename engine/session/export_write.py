"""Writing an export's files as session files are written: guarded, atomic, owner-only.

An export folder is a place others can plant things in, and its tables hold interview
answers. So every file is opened the way `engine.file_limits` opens session files (no link
followed, never blocking on a FIFO), written to a hidden temporary file beside its place,
fsynced and renamed over it (a kill leaves the old table or the new one, never a table cut
mid-row), with mode 0600; an existing export is replaced only when asked (`force`); and CSV
text cells that a spreadsheet would run as formulas are neutralised (OWASP: a leading `'`).
"""

from __future__ import annotations

import contextlib
import csv
import math
import os
import stat
from collections.abc import Callable, Iterable, Mapping
from pathlib import Path
from typing import IO, Any

from engine.errors import WumpusError
from engine.file_limits import open_for_writing
from engine.session.errors import printable
from engine.session.export_columns import FORMULA_PREFIXES, TABLE_COLUMNS

FILE_MODE = 0o600
FOLDER_MODE = 0o700

Writer = Callable[[IO[bytes]], None]
"""Writes one file's content to the binary stream it is given."""


class ExportError(WumpusError):
    """An export could not be written, or would have replaced one it must not; the message
    says what, and that an earlier export was left as it was."""


def neutralise(text: str) -> str:
    """`text` as a CSV cell a spreadsheet shows as text: a `'` before = + - @ tab or CR."""
    return "'" + text if text.startswith(FORMULA_PREFIXES) else text


def csv_cell(value: Any, column_type: str) -> str:
    """One CSV cell of a column of `column_type`: empty for null, `true`/`false` for
    booleans (every reader's spelling), NaN/inf as pandas spells them, text neutralised."""
    if value is None:
        return ""
    if column_type == "bool":
        return "true" if value else "false"
    if column_type == "float64":
        number = float(value)
        if math.isnan(number):
            return "nan"
        if math.isinf(number):
            return "inf" if number > 0 else "-inf"
        return repr(number)
    if column_type == "int64":
        return str(int(value))
    return neutralise(str(value))


def csv_writer(table: str, rows: Iterable[Mapping[str, Any]]) -> Writer:
    """The writer of `table` as CSV (a header, then one line per row, UTF-8)."""
    columns = TABLE_COLUMNS[table]

    def write(stream: IO[bytes]) -> None:
        import io

        text = io.TextIOWrapper(stream, encoding="utf-8", newline="", write_through=True)
        try:
            out = csv.writer(text)
            out.writerow([column.name for column in columns])
            for row in rows:
                out.writerow([csv_cell(row.get(c.name), c.type) for c in columns])
            text.flush()
        finally:
            text.detach()  # the caller closes the file; the wrapper must not

    return write


def parquet_writer(table: str, rows: list[Mapping[str, Any]]) -> Writer:
    """The writer of `table` as Parquet, with the table's fixed Arrow schema (exact values).

    Raises `RuntimeError` at once when pyarrow is not installed, before any file is opened.
    """
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError as error:
        raise RuntimeError(
            "Parquet needs pyarrow: pip install 'wumpus-tui[parquet]' (or use --format csv)"
        ) from error
    from engine.session.export_columns import arrow_schema

    schema = arrow_schema(table)
    data = {field.name: [row.get(field.name) for row in rows] for field in schema}

    def write(stream: IO[bytes]) -> None:
        pq.write_table(pa.table(data, schema=schema), stream)

    return write


def existing_files(out: Path, names: Iterable[str]) -> list[str]:
    """Which of `names` (paths relative to `out`) are there already, as anything at all."""
    return [name for name in names if os.path.lexists(out / name)]


def write_files(out: Path | str, files: Mapping[str, Writer], *, force: bool = False) -> list[Path]:
    """Write each of `files` (relative path → writer) under `out`; return the paths written.

    Refuses (`ExportError`, nothing written) when one of them exists unless `force`; a folder
    on the way that is a link or not a folder is refused even then. Every file is written in
    full to a temporary file first, and only when all are written are they renamed into
    place, so a failure while writing (a full disk, a writer's error) leaves the earlier
    export as it was.
    """
    out = Path(out).expanduser()
    if not force:
        there = existing_files(out, files)
        if there:
            listed = ", ".join(printable(name) for name in there[:3])
            raise ExportError(
                f"{printable(str(out))} already holds an export ({listed}): pass --force to "
                "replace it (nothing was written)"
            )
    folders = sorted({(out / name).parent for name in files})
    _make_folder(out, link_allowed=True)
    for folder in folders:
        if folder != out:
            _make_folder(folder, link_allowed=False)
    staged: list[tuple[Path, Path]] = []
    try:
        for name, writer in files.items():
            target = out / name
            staged.append((_write_temporary(target, writer), target))
        for tmp, target in staged:
            os.replace(tmp, target)
    except OSError as error:
        raise ExportError(
            f"could not write {printable(str(error.filename or out))} "
            f"({error.strerror or error}); an earlier export there was left as it was"
        ) from error
    finally:
        for tmp, _ in staged:
            with contextlib.suppress(OSError):
                os.unlink(tmp)  # only those not renamed are still there
    for folder in folders:
        _fsync_folder(folder)
    return [out / name for name in files]


def _make_folder(folder: Path, *, link_allowed: bool) -> None:
    """Create `folder` (mode 0700), or check that the one there is a folder.

    A table's folder inside the export must not be a link (one planted there would send the
    table elsewhere); the export folder the user names may be one, on purpose.
    """
    try:
        info = os.lstat(folder)
    except FileNotFoundError:
        try:
            folder.mkdir(mode=FOLDER_MODE, parents=True)
        except OSError as error:
            raise ExportError(
                f"cannot create the folder {printable(str(folder))} ({error.strerror or error})"
            ) from error
        return
    if stat.S_ISLNK(info.st_mode) and not link_allowed:
        raise ExportError(f"{printable(str(folder))} is a link: refused, nothing was written")
    if not folder.is_dir():
        raise ExportError(f"{printable(str(folder))} is not a folder: nothing was written")


def _write_temporary(target: Path, writer: Writer) -> Path:
    """Write `target`'s content to `.<name>.tmp` beside it (never through a link, never
    blocking), flushed to disk, mode 0600; return the temporary file's path."""
    tmp = target.with_name(f".{target.name}.tmp")
    # A killed export's leftover, or a planted link or FIFO: unlinking removes the entry
    # itself, never what a link points to; the exclusive create below then follows nothing.
    with contextlib.suppress(FileNotFoundError):
        os.unlink(tmp)
    fd = open_for_writing(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, FILE_MODE)
    try:
        with os.fdopen(fd, "wb", closefd=False) as stream:
            writer(stream)
            stream.flush()
        if hasattr(os, "fchmod"):  # created 0600 already; this undoes a umask's oddities
            os.fchmod(fd, FILE_MODE)
        os.fsync(fd)
    except BaseException:
        os.close(fd)
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise
    os.close(fd)
    return tmp


def _fsync_folder(folder: Path) -> None:
    """Flush a folder's entries so the renames survive a power cut (best effort)."""
    with contextlib.suppress(OSError):
        fd = os.open(folder, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)
