"""The tables a batch appends to (a sweep's ``runs.csv``, ``barn --out``'s
rows): one writer at a time, never through a symbolic link, and a damaged
line reported by its number rather than run again.

- **One writer.** :class:`AppendLock` opens the table for appending and
  takes ``flock(LOCK_EX | LOCK_NB)`` on it for the whole batch, before the
  finished rows are read: a second batch on the same table is refused at
  once (one line), so two sessions can never both run, and write, a run.
  ``flock`` is per host: a table on a network file system shared by two
  hosts is not guarded (docs/batches.md).
- **No links.** The table is opened with ``O_NOFOLLOW`` and must be a
  regular file: a ``runs.csv`` that is a symbolic link (or a directory, a
  FIFO) is refused, not written through.
- **Damage.** :func:`read_table_lines` returns the table's lines with
  their numbers; a last line without its newline (a batch killed while
  writing it) is cut off and said so (:attr:`AppendLock.repaired`); bytes
  that are not UTF-8 are a refusal naming the line. What a damaged line
  means is the caller's (a sweep row of the wrong width, a barn row that
  is not JSON): refused with its line number, the table left as it was.
"""

import errno
import fcntl
import os
import stat

MAX_TABLE_BYTES = 512 * 1024 * 1024
"""A table read back for resume is at most 512 MiB (10^6 sweep rows of
some 200 bytes)."""


class TableError(ValueError):
    """A table that cannot be used; one line naming it (and the line)."""


def refuse_link(path, what="output"):
    """Refuses a ``path`` that is a symbolic link (dangling or not)."""
    if os.path.islink(path):
        raise TableError(f"{path}: is a symbolic link; {what} files are "
                         "not written through links")


class AppendLock:
    """``path`` opened for appending (created if absent), locked for this
    process until :meth:`close`. Raises :class:`TableError` for a link, a
    file that is not regular, or a table another process holds."""

    def __init__(self, path):
        self.path = os.fspath(path)
        self.repaired = 0
        """Bytes of a cut-short last line removed by :meth:`read`."""
        refuse_link(self.path, "table")
        try:
            fd = os.open(self.path, os.O_RDWR | os.O_APPEND | os.O_CREAT
                         | os.O_NOFOLLOW | os.O_NONBLOCK, 0o644)
        except OSError as e:
            if e.errno == errno.ELOOP:
                raise TableError(f"{self.path}: is a symbolic link; "
                                 "refused") from None
            what = ("is a directory" if e.errno == errno.EISDIR
                    else f"cannot be opened: {e.strerror}")
            raise TableError(f"{self.path}: {what}") from None
        try:
            if not stat.S_ISREG(os.fstat(fd).st_mode):
                raise TableError(f"{self.path}: not a regular file")
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                raise TableError(
                    f"{self.path}: another batch is writing this table "
                    "(a second run on the same --out?); wait for it to "
                    "end or choose another --out") from None
        except BaseException:
            os.close(fd)
            raise
        os.set_blocking(fd, True)
        self.fd = fd

    def read(self) -> list[tuple[int, str]]:
        """(line number, text) of every complete line; a last line cut
        short is removed from the file (:attr:`repaired`)."""
        size = os.fstat(self.fd).st_size
        if size > MAX_TABLE_BYTES:
            raise TableError(f"{self.path}: {size:,} bytes, more than the "
                             f"{MAX_TABLE_BYTES:,} a table may have")
        data = os.pread(self.fd, size, 0) if size else b""
        if data and not data.endswith(b"\n"):
            keep = data.rfind(b"\n") + 1
            self.repaired = len(data) - keep
            os.ftruncate(self.fd, keep)
            data = data[:keep]
        lines = []
        for number, raw in enumerate(data.split(b"\n")[:-1], 1):
            try:
                lines.append((number, raw.decode("utf-8")))
            except UnicodeDecodeError:
                raise TableError(f"{self.path}: line {number}: not UTF-8 "
                                 "text; the table is left as it was: fix "
                                 "or delete that line") from None
        return lines

    def write(self, text: str) -> None:
        """Appends ``text`` (whole lines) and flushes it to the file."""
        data = text.encode("utf-8")
        while data:
            data = data[os.write(self.fd, data):]

    def close(self) -> None:
        if self.fd is not None:
            os.close(self.fd)  # Releases the lock.
            self.fd = None


def write_new(path, data: bytes, *, force: bool, option: str) -> None:
    """Writes ``data`` at ``path``: refused (``TableError``) if a file is
    there and not ``force``, or if ``path`` is a symbolic link. Written
    aside and renamed, so a reader never sees half a file."""
    path = os.fspath(path)
    refuse_link(path)
    if os.path.lexists(path) and not force:
        raise TableError(f"{option}: {path} exists; add --force to replace "
                         "it, or choose another folder")
    temp = f"{path}.{os.getpid()}.tmp"
    with open(temp, "wb") as f:
        f.write(data)
    os.replace(temp, path)


MAX_JSON_DIGITS = 19
"""An integer in a table or cache is at most 19 digits (2⁶³ has 19): a
400-digit one is refused while it is parsed, before it can overflow a
float (``math.isfinite``) or an index."""


def _bounded_int(text: str) -> int:
    if len(text.lstrip("-")) > MAX_JSON_DIGITS:
        raise ValueError(f"an integer of {len(text.lstrip('-'))} digits "
                         f"(at most {MAX_JSON_DIGITS})")
    return int(text)


def _no_constant(name):
    raise ValueError(f"{name} is not a number JSON allows")


def loads_bounded(text):
    """``json.loads`` of a table's or cache's text, refusing (ValueError)
    integers beyond :data:`MAX_JSON_DIGITS` digits and the non-JSON
    constants NaN and Infinity."""
    import json
    return json.loads(text, parse_int=_bounded_int,
                      parse_constant=_no_constant)
