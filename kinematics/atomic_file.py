# SPDX-License-Identifier: GPL-3.0-or-later
"""Safe file access: atomic writes (the new file appears whole or not at all, and a failed
write leaves the old file as it was) and capped reads of untrusted text files."""

import os
import stat
import tempfile

__all__ = ["write_atomically", "read_text_file"]


def write_atomically(path, write):
    """Call write(temporary_path) to write the file (the temporary path ends in the same
    extension), then fsync it and os.replace it onto
    `path` (a temporary file in the same folder, so the replace is atomic).  On any error
    the temporary file is removed and the error raised; OSError names the path.  The file
    keeps the permissions of the one it replaces; a new file gets those of open() (0666
    less the umask)."""
    path = os.fspath(path)
    folder = os.path.dirname(os.path.abspath(path))
    # the same extension: writers that go by it (FreeCAD's Mesh) write the right format
    tmp = None
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{os.path.basename(path)}.",
                                   suffix=".tmp" + os.path.splitext(path)[1], dir=folder)
        os.close(fd)
        os.chmod(tmp, _file_mode(path))     # mkstemp makes it private (0600)
        write(tmp)
        with open(tmp, "rb+") as fh:
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except OSError as exc:
        _remove(tmp)
        raise OSError(exc.errno, f"cannot write {path}: {exc.strerror or exc}") from exc
    except BaseException:
        _remove(tmp)
        raise
    return path


def _file_mode(path):
    """Permission bits for the file at `path`: its own if it exists, else 0666 less the
    umask."""
    try:
        return os.stat(path).st_mode & 0o7777
    except OSError:
        umask = os.umask(0)
        os.umask(umask)
        return 0o666 & ~umask


def _remove(tmp):
    if tmp is None:
        return
    try:
        os.remove(tmp)
    except OSError:
        pass


def read_text_file(path, max_bytes, kind):
    """The UTF-8 text of the regular file at `path` (checked before it is opened, so a FIFO
    cannot block, and again once open), at most `max_bytes` long.  ValueError naming the
    path and `kind` ("mechanism file" ...) for anything else; OSError naming the path when
    it cannot be read."""
    path = os.fspath(path)
    try:
        if not stat.S_ISREG(os.stat(path).st_mode):
            raise ValueError(f"{path}: not a regular file")
        with open(path, "rb") as fh:
            if not stat.S_ISREG(os.fstat(fh.fileno()).st_mode):
                raise ValueError(f"{path}: not a regular file")
            raw = fh.read(max_bytes + 1)
    except IsADirectoryError:
        raise ValueError(f"{path}: not a regular file (a folder)") from None
    except OSError as exc:
        raise OSError(exc.errno, f"cannot read {path}: {exc.strerror or exc}") from None
    if len(raw) > max_bytes:
        size = f"{max_bytes // 1024} KiB" if max_bytes % 1024 == 0 else f"{max_bytes} bytes"
        raise ValueError(f"{path}: larger than {size}, the cap for a {kind}")
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError:
        raise ValueError(f"{path}: not a valid {kind} (not UTF-8 text)") from None
