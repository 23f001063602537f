"""Reading a file that may be hostile: only a regular file, at most a
stated number of bytes, never a block on a FIFO.

Every file a command reads (a scenario, a BARN ``.world`` and its path
``.npy``, a sweep spec, a ``--reuse`` or ``--barn-results`` JSON file) goes
through :func:`read_bounded`, so each has one cap and one message:

- a FIFO, a device, a socket or a directory is refused from ``fstat`` on a
  descriptor opened with ``O_NONBLOCK`` (opening a FIFO with no writer
  returns at once, and nothing is read from it);
- at most ``max_bytes`` are read (``/dev/zero`` is a character device and
  refused before; a file growing while read stops at the cap).
"""

import os
import stat


class FileRefused(ValueError):
    """A file that was not read; the message is one line naming it."""


def _special_kind(mode) -> str:
    for test, name in ((stat.S_ISFIFO, "a FIFO (named pipe)"),
                       (stat.S_ISCHR, "a character device"),
                       (stat.S_ISBLK, "a block device"),
                       (stat.S_ISSOCK, "a socket"),
                       (stat.S_ISDIR, "a directory")):
        if test(mode):
            return name
    return "not a regular file"


def read_bounded(path, max_bytes: int, what: str = "file") -> bytes:
    """The bytes of the regular file ``path``, at most ``max_bytes`` of
    them; raises :class:`FileRefused` (``PATH: why``) otherwise. ``what``
    names the kind of file in the size message (e.g. ``a scenario
    file``)."""
    path = os.fspath(path)
    try:
        info = os.stat(path)
    except FileNotFoundError:
        raise FileRefused(f"{path}: no such file") from None
    except OSError as e:
        raise FileRefused(f"{path}: cannot be read: {e.strerror}") from None
    if stat.S_ISDIR(info.st_mode):
        raise FileRefused(f"{path}: is a directory, not {what}")
    if not stat.S_ISREG(info.st_mode):
        raise FileRefused(f"{path}: is {_special_kind(info.st_mode)}, not "
                          "a regular file; refused unread")
    try:
        # O_NONBLOCK: should the path have become a FIFO since stat(), the
        # open returns at once and fstat below refuses it.
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
    except OSError as e:
        raise FileRefused(f"{path}: cannot be read: {e.strerror}") from None
    try:
        info = os.fstat(fd)
        if not stat.S_ISREG(info.st_mode):
            raise FileRefused(f"{path}: is {_special_kind(info.st_mode)}, "
                              "not a regular file; refused unread")
        if info.st_size > max_bytes:
            raise FileRefused(f"{path}: is {info.st_size:,} bytes, more "
                              f"than the {max_bytes:,} {what} may have")
        chunks, size = [], 0
        while size <= max_bytes:
            chunk = os.read(fd, max_bytes + 1 - size)
            if not chunk:
                break
            chunks.append(chunk)
            size += len(chunk)
        data = b"".join(chunks)
    except OSError as e:
        raise FileRefused(f"{path}: cannot be read: {e.strerror}") from None
    finally:
        os.close(fd)
    if len(data) > max_bytes:  # It grew after fstat.
        raise FileRefused(f"{path}: is more than the {max_bytes:,} bytes "
                          f"{what} may have")
    return data
