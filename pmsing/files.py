"""Writing output files safely: all or nothing, with one-line errors.

Every file pmsing writes (trajectories, pages, figures) goes to a temporary file in the target's
directory and is renamed over the target only when complete, so an interrupted or failed write never
leaves a truncated file, and never destroys the previous one.
"""

from __future__ import annotations

import contextlib
import os
from typing import Callable, Iterator

from .exceptions import PmsingError


class OutputFileError(PmsingError):
    """An output file cannot be written (missing directory, a directory's name, no permission)."""


def check_output_path(filename: str | os.PathLike[str], what: str = "output") -> str:
    """The path as a string, refused with one line when it cannot be written."""
    name = os.fspath(filename)
    if not name or os.path.isdir(name):
        raise OutputFileError(f"{what} {name!r} is a directory, not a file name")
    folder = os.path.dirname(os.path.abspath(name))
    if not os.path.isdir(folder):
        raise OutputFileError(f"{what} {name}: the directory {folder} does not exist")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise OutputFileError(f"{what} {name}: the directory {folder} is not writable")
    if os.path.exists(name) and not os.access(name, os.W_OK):
        raise OutputFileError(f"{what} {name}: the file is not writable")
    return name


@contextlib.contextmanager
def atomic_path(filename: str | os.PathLike[str], what: str = "output") -> Iterator[str]:
    """A temporary path beside ``filename``; renamed over it when the block succeeds, removed if not."""
    name = check_output_path(filename, what)
    folder = os.path.dirname(os.path.abspath(name))
    suffix = os.path.splitext(name)[1]
    try:
        import tempfile  # here only: tempfile pulls in shutil and random (3 ms of every start)

        handle, temporary = tempfile.mkstemp(prefix=".pmsing-", suffix=suffix, dir=folder)
    except OSError as exc:
        raise OutputFileError(f"{what} {name}: cannot be written ({exc.strerror})") from None
    os.close(handle)
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(temporary, 0o666 & ~umask)  # mkstemp's 0600 is for the temporary, not the result
    try:
        yield temporary
        os.replace(temporary, name)
    except OSError as exc:
        raise OutputFileError(f"{what} {name}: cannot be written ({exc.strerror})") from None
    finally:
        if os.path.exists(temporary):
            os.unlink(temporary)


def write_text(filename: str | os.PathLike[str], text: str, what: str = "output") -> None:
    """Write UTF-8 text all or nothing."""
    with atomic_path(filename, what) as temporary:
        with open(temporary, "w", encoding="utf-8") as stream:
            stream.write(text)


def write_with(filename: str | os.PathLike[str], writer: Callable[[str], None], what: str = "output") -> None:
    """Let ``writer(path)`` write a temporary file, then move it into place (figures)."""
    with atomic_path(filename, what) as temporary:
        writer(temporary)


def read_text_bounded(filename: str | os.PathLike[str], limit: int, what: str,
                      missing: type[PmsingError], malformed: type[PmsingError], hint: str = "") -> str:
    """An untrusted input file as UTF-8 text of at most ``limit`` bytes, with one-line errors:
    ``missing`` when it cannot be read, ``malformed`` when it is too large or not UTF-8."""
    name = os.fspath(filename)
    try:
        with open(name, "rb") as stream:
            raw = stream.read(limit + 1)
    except FileNotFoundError:
        raise missing(f"{name}: no such {what}") from None
    except IsADirectoryError:
        raise missing(f"{name}: is a directory, not a {what}") from None
    except OSError as exc:
        raise missing(f"{name}: cannot be read ({exc.strerror})") from None
    if len(raw) > limit:
        raise malformed(f"{name}: larger than the {limit}-byte limit for a {what}{hint}")
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError:
        raise malformed(f"{name}: not UTF-8 text") from None
