"""Every file the studio reads, read one way: below the runs folder, no symbolic link anywhere.

`RunsTree(root)` is the runs folder. A name is a POSIX path below it ("table1/summary.json").
`read_bytes` walks down from the root one component at a time, each folder opened by its
descriptor with O_DIRECTORY and O_NOFOLLOW relative to the one above, and opens the last
component with O_NOFOLLOW and O_NONBLOCK; a link at any component, anything that is not a
regular file (a folder, a FIFO, a device), a file with a second name (a hard link, which could
be a file outside), a file larger than the limit, or a file whose resolved path is not below
the root raises `Refused`. `entries` lists a folder reached the same way without following its
links; `is_file` and `is_dir` look without following one either. `Refused` is an OSError, so a
caller that treats a missing file as absent treats a refused one alike: nothing from outside is
ever read.
`Redactor` takes the server's absolute paths out of what the page is sent.
"""

from __future__ import annotations

import errno
import os
import stat
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

MAX_READ_BYTES = 128 * 1024 * 1024  # the largest file the studio reads (a long decisions log)
_O_CLOEXEC = getattr(os, "O_CLOEXEC", 0)
_O_NOFOLLOW = getattr(os, "O_NOFOLLOW", 0)
_O_DIRECTORY = getattr(os, "O_DIRECTORY", 0)
_DIR_FLAGS = os.O_RDONLY | _O_DIRECTORY | _O_NOFOLLOW | _O_CLOEXEC
_FILE_FLAGS = (
    os.O_RDONLY
    | _O_NOFOLLOW
    | _O_CLOEXEC
    | getattr(os, "O_NONBLOCK", 0)  # a FIFO planted as a run file must not block the open
    | getattr(os, "O_NOCTTY", 0)
    | getattr(os, "O_BINARY", 0)
)
# Descriptor-relative opens need dir_fd support (Linux, macOS, the BSDs); elsewhere the same
# rules hold through an lstat of every component and a resolved-path check.
_DIR_FD = (
    os.open in os.supports_dir_fd
    and os.stat in os.supports_dir_fd
    and os.scandir in os.supports_fd
    and bool(_O_NOFOLLOW)
    and bool(_O_DIRECTORY)
)


class Refused(OSError):
    """A name the studio will not read: a link on the way, not a regular file, or outside."""

    def __init__(self, name: str, why: str) -> None:
        super().__init__(errno.EACCES, f"{name}: {why}")
        self.name, self.why = name, why


def split(name: str) -> tuple[str, ...]:
    """The components of `name` below the root (() for the root itself: "" or ".").

    Refused: an absolute name, a backslash or NUL, and empty, "." or ".." components (and a
    drive-like component where the system has drives).
    """
    if name in ("", "."):
        return ()
    if name.startswith("/") or "\\" in name or "\x00" in name:
        raise Refused(name, "not a name below the runs folder")
    parts = tuple(name.split("/"))
    if any(p in ("", ".", "..") for p in parts) or (os.name == "nt" and ":" in name):
        raise Refused(name, "not a name below the runs folder")
    return parts


@dataclass(frozen=True)
class Entry:
    """One entry of a listed folder: its name and kind ("dir" or "file"; links are left out)."""

    name: str
    kind: str


class RunsTree:
    """The runs folder, read without following links (see the module docstring)."""

    def __init__(self, root: Path | str) -> None:
        given = Path(root)
        self.given = given
        self.root = Path(os.path.realpath(given))

    # --- reading -------------------------------------------------------------------------

    def read_bytes(self, name: str, limit: int = MAX_READ_BYTES) -> bytes:
        """The content of the regular file `name` (Refused or another OSError otherwise)."""
        parts = split(name)
        if not parts:
            raise Refused(name, "not a file")
        with self._folder(parts[:-1], name) as parent:
            fd = self._open_file(parent, parts, name)
        try:
            info = os.fstat(fd)
            if not stat.S_ISREG(info.st_mode):
                raise Refused(name, "not a regular file")
            if info.st_nlink > 1:  # a hard link: the same file has a name elsewhere, maybe outside
                raise Refused(name, "a hard link")
            if info.st_size > limit:
                raise Refused(name, f"larger than {limit} bytes")
            self._check_under_root(fd, parts, name)
            chunks, size = [], 0
            while size <= limit:
                chunk = os.read(fd, min(1 << 20, limit + 1 - size))
                if not chunk:
                    break
                chunks.append(chunk)
                size += len(chunk)
            if size > limit:
                raise Refused(name, f"larger than {limit} bytes")
            return b"".join(chunks)
        finally:
            os.close(fd)

    def read_text(self, name: str, limit: int = MAX_READ_BYTES) -> str:
        """The file `name` as UTF-8 text (undecodable bytes replaced)."""
        return self.read_bytes(name, limit).decode("utf-8", "replace")

    def entries(self, name: str = "") -> list[Entry]:
        """The folders and regular files in folder `name`, sorted; links and others left out."""
        out = []
        with self._scan(name) as listing:
            for item in listing:
                if item.is_symlink():
                    continue
                if item.is_dir(follow_symlinks=False):
                    out.append(Entry(item.name, "dir"))
                elif item.is_file(follow_symlinks=False):
                    out.append(Entry(item.name, "file"))
        return sorted(out, key=lambda e: e.name)

    def _info(self, name: str) -> os.stat_result | None:
        """lstat of `name` when it is a regular file or a folder reached without links."""
        try:
            parts = split(name)
            if not parts:
                return os.stat(self.root)
            with self._folder(parts[:-1], name) as parent:
                if _DIR_FD:
                    info = os.stat(parts[-1], dir_fd=parent, follow_symlinks=False)
                else:
                    info = os.lstat(self._plain_path(parts, name))
        except OSError:
            return None
        return info if stat.S_ISREG(info.st_mode) or stat.S_ISDIR(info.st_mode) else None

    def is_file(self, name: str) -> bool:
        info = self._info(name)
        return info is not None and stat.S_ISREG(info.st_mode)

    def is_dir(self, name: str) -> bool:
        info = self._info(name)
        return info is not None and stat.S_ISDIR(info.st_mode)

    def links_in(self, name: str, depth: int = 2) -> str | None:
        """The first link (or special file) in folder `name` and its subfolders down to
        `depth`, by its name below the root; None when everything is a plain file or folder."""
        with self._scan(name) as listing:
            items = sorted(listing, key=lambda i: i.name)
        for item in items:
            inner = f"{name}/{item.name}" if name else item.name
            folder = item.is_dir(follow_symlinks=False)
            if item.is_symlink() or not (folder or item.is_file(follow_symlinks=False)):
                return inner
            if folder and depth > 1:
                found = self.links_in(inner, depth - 1)
                if found is not None:
                    return found
        return None

    # --- names ---------------------------------------------------------------------------

    def path(self, name: str) -> Path:
        """The absolute path of `name` (for writing: the tuning session's run folder)."""
        return self.root.joinpath(*split(name))

    def name_of(self, path: Path) -> str:
        """The name below the root of a path the studio made itself (ValueError if outside)."""
        return Path(os.path.realpath(path)).relative_to(self.root).as_posix()

    def name_below(self, path: str | Path) -> str | None:
        """The name below the root of a path a file names (relative: to the working folder),
        without resolving links (the read refuses them); None when it is not below the root."""
        where = Path(os.path.abspath(path))
        for root in (self.root, Path(os.path.abspath(self.given))):
            if where != root and where.is_relative_to(root):
                return where.relative_to(root).as_posix()
        return None

    # --- internals -----------------------------------------------------------------------

    @contextmanager
    def _scan(self, name: str) -> Iterator[Iterator[os.DirEntry[str]]]:
        """The entries of folder `name`, reached without following links."""
        parts = split(name)
        with self._folder(parts, name) as fd:
            if _DIR_FD:
                with os.scandir(fd) as listing:
                    yield listing
            else:
                with os.scandir(self._plain_path(parts, name)) as plain:
                    yield plain

    @contextmanager
    def _folder(self, parts: tuple[str, ...], name: str) -> Iterator[int]:
        """A descriptor of folder root/parts, every component opened without following links
        (-1 where descriptor-relative opens are not available: the lstat walk instead)."""
        if not _DIR_FD:
            self._lstat_walk(parts, name)
            yield -1
            return
        fd = os.open(self.root, _DIR_FLAGS)
        try:
            for part in parts:
                try:
                    inner = os.open(part, _DIR_FLAGS, dir_fd=fd)
                except OSError as exc:
                    if exc.errno in (errno.ELOOP, errno.ENOTDIR, errno.EMLINK):
                        raise Refused(name, "a link or a file on the way") from None
                    raise
                os.close(fd)
                fd = inner
            yield fd
        finally:
            os.close(fd)

    def _open_file(self, parent: int, parts: tuple[str, ...], name: str) -> int:
        try:
            if _DIR_FD:
                return os.open(parts[-1], _FILE_FLAGS, dir_fd=parent)
            return os.open(self._plain_path(parts, name), _FILE_FLAGS)
        except OSError as exc:
            if exc.errno in (errno.ELOOP, errno.EMLINK):
                raise Refused(name, "a symbolic link") from None
            raise

    def _lstat_walk(self, parts: tuple[str, ...], name: str) -> None:
        current = self.root
        for part in parts:
            current = current / part
            info = os.lstat(current)
            if stat.S_ISLNK(info.st_mode) or not stat.S_ISDIR(info.st_mode):
                raise Refused(name, "a link or a file on the way")

    def _plain_path(self, parts: tuple[str, ...], name: str) -> Path:
        path = self.root.joinpath(*parts)
        if parts and os.path.islink(path):
            raise Refused(name, "a symbolic link")
        return path

    def _check_under_root(self, fd: int, parts: tuple[str, ...], name: str) -> None:
        """The opened file's resolved path lies below the root (a second, independent check)."""
        try:
            where = os.readlink(f"/proc/self/fd/{fd}")
        except OSError:
            where = os.path.realpath(self.root.joinpath(*parts))
        if not Path(where).is_relative_to(self.root):
            raise Refused(name, "outside the runs folder")


class Redactor:
    """Takes the server's absolute paths out of what the page is sent: the runs folder becomes
    names below it, other absolute paths their last component, the package's folder a word."""

    def __init__(self, tree: RunsTree, also: tuple[Path, ...] = ()) -> None:
        spellings = {str(tree.root), str(tree.given), str(tree.given.absolute())}
        self._roots = sorted((s for s in spellings if s not in ("", ".")), key=len, reverse=True)
        others = {str(p) for p in also} | {os.path.realpath(p) for p in also}
        self._others = sorted((s for s in others if len(s) > 1), key=len, reverse=True)

    def text(self, text: str) -> str:
        """`text` with every spelling of the runs folder and the other folders replaced."""
        if "/" not in text and "\\" not in text:
            return text
        for root in self._roots:
            if root in text:
                text = text.replace(root + os.sep, "").replace(root, ".")
        if _looks_absolute(text):  # a path outside the runs folder: its last component only
            return "…/" + text.replace("\\", "/").rstrip("/").rpartition("/")[2]
        for other in self._others:
            if other in text:
                text = text.replace(other, "…")
        return text

    def value(self, value: Any) -> Any:
        """A JSON-like value with every string passed through `text`."""
        if isinstance(value, str):
            return self.text(value)
        if isinstance(value, dict):
            return {k: self.value(v) for k, v in value.items()}
        if isinstance(value, list | tuple):
            return [self.value(v) for v in value]
        return value


def _looks_absolute(text: str) -> bool:
    """A whole string that is an absolute path (one line, no spaces around it)."""
    if "\n" in text or text != text.strip() or len(text) > 4096:
        return False
    return (text.startswith("/") and text.count("/") > 1) or (
        len(text) > 2 and text[1] == ":" and text[2] in "\\/"
    )
