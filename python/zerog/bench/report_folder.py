"""The report folder of a bench run, and the one rule for it: zerog never deletes or
overwrites a file it did not write.

A run writes into a fresh staging folder beside ``--out`` and moves it into place whole when
it has finished, so an interrupted or failed run leaves ``--out`` as it was. ``--out`` may be
a new path or an empty folder; a folder that holds a previous zerog report (it has the
:data:`MARKER` file, listing what that run wrote) is replaced only when the user asks for it
(``overwrite``), and only if it holds nothing but what the marker lists.

What is deleted of an old report is what :func:`claim` found in it and checked against the
marker, never what a marker says (a marker is a file anyone can edit): each name is removed
relative to an open descriptor of its folder, opened without following links, so a link put
anywhere into the old report while the run ran leads nowhere outside it. A link as ``--out``
is refused.
"""

from __future__ import annotations

import json
import os
import shutil
import signal
import stat
import tempfile
import threading
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path, PurePosixPath
from typing import Callable, Iterator, List, Optional, Set, Type

#: The file that marks a folder as a zerog bench report, with the list of what the run wrote.
MARKER = ".zerog-bench-report.json"
_KIND = "zerog bench report"
#: A marker is a list of a few dozen names.
_MARKER_MAX_BYTES = 2**20
#: The prefixes of the folders zerog makes beside ``--out`` (short: the name stays legal
#: whatever the length of ``--out``'s own name).
STAGING_PREFIX = ".zerog-staging-"
ASIDE_PREFIX = ".zerog-old-"
#: How many foreign names an error lists before "and N more".
_SHOWN = 5
_NO_FOLLOW_DIR = os.O_RDONLY | os.O_DIRECTORY | os.O_NOFOLLOW | getattr(os, "O_CLOEXEC", 0)


class PublishError(ValueError):
    """The finished report could not be moved into place; it is kept where the message says."""


def _raise(error: OSError) -> None:
    raise error


def _entries(folder: Path) -> List[str]:
    """Every path below ``folder``, relative to it (folders end with ``/``), links not
    followed (a link is an entry, not a tree); an unreadable folder is an ``OSError``."""
    found: List[str] = []
    for root, dirs, files in os.walk(folder, onerror=_raise, followlinks=False):
        rel = PurePosixPath(Path(root).relative_to(folder))
        for d in dirs:
            found.append(str(rel / d) + ("" if (Path(root) / d).is_symlink() else "/"))
        found.extend(str(rel / f) for f in files)
    return sorted(e[2:] if e.startswith("./") else e for e in found)


def _safe_name(name: str) -> bool:
    """A marker entry that can only name something inside the folder: relative, normalised,
    without ``..``."""
    p = PurePosixPath(name.rstrip("/"))
    return bool(name) and not p.is_absolute() and str(p) == name.rstrip("/") and ".." not in p.parts and "." not in p.parts


def _listed(folder: Path) -> Optional[Set[str]]:
    """The names the marker of ``folder`` lists that can only be inside it; ``None`` when it
    has no marker, or one zerog did not write (not a regular file, not the marker's JSON)."""
    marker = folder / MARKER
    try:
        if not stat.S_ISREG(os.lstat(marker).st_mode) or os.lstat(marker).st_size > _MARKER_MAX_BYTES:
            return None
        data = json.loads(marker.read_text())
    except (OSError, ValueError, RecursionError):
        return None
    if not isinstance(data, dict) or data.get("kind") != _KIND or not isinstance(data.get("files"), list):
        return None
    return {f for f in data["files"] if isinstance(f, str) and _safe_name(f)} | {MARKER}


def _foreign(folder: Path, entries: List[str], listed: Set[str]) -> List[str]:
    """The entries of ``folder`` its marker does not list, or not as the kind zerog writes
    (a regular file or a real folder)."""
    foreign = []
    for entry in entries:
        mode = os.lstat(folder / entry.rstrip("/")).st_mode
        if entry not in listed or not (stat.S_ISDIR(mode) or stat.S_ISREG(mode)):
            foreign.append(entry)
    return foreign


def _names(entries: List[str]) -> str:
    more = f" and {len(entries) - _SHOWN} more" if len(entries) > _SHOWN else ""
    return ", ".join(repr(e) for e in entries[:_SHOWN]) + more


def _remove_checked(folder: Path, entries: List[str]) -> bool:
    """Removes ``entries`` (checked by :func:`claim`) from ``folder``, deepest first, each
    relative to its parent's descriptor, never through a link: a regular file is unlinked, a
    folder removed only when empty. True when ``folder`` itself could be removed (nothing
    else was in it)."""
    try:
        root = os.open(folder, _NO_FOLLOW_DIR)
    except OSError:
        return False  # not a real folder any more: nothing in it is touched
    try:
        for entry in sorted(entries, key=lambda e: e.rstrip("/").count("/"), reverse=True):
            *parents, name = entry.rstrip("/").split("/")
            try:
                fd = _open_below(root, parents)
            except OSError:
                continue  # a folder on the way is gone or is a link now: kept
            try:
                mode = os.stat(name, dir_fd=fd, follow_symlinks=False).st_mode
                if entry.endswith("/") and stat.S_ISDIR(mode):
                    os.rmdir(name, dir_fd=fd)
                elif not entry.endswith("/") and stat.S_ISREG(mode):
                    os.unlink(name, dir_fd=fd)
            except OSError:
                pass  # gone, or a folder the user added to: kept
            finally:
                os.close(fd)
    finally:
        os.close(root)
    try:
        folder.rmdir()
        return True
    except OSError:
        return False


def _open_below(root: int, parts: List[str]) -> int:
    """A new descriptor of the folder ``parts`` below the open folder ``root``, each step
    opened without following a link."""
    fd = os.dup(root)
    for part in parts:
        try:
            next_fd = os.open(part, _NO_FOLLOW_DIR, dir_fd=fd)
        finally:
            os.close(fd)
        fd = next_fd
    return fd


@contextmanager
def _uninterrupted() -> Iterator[None]:
    """Ctrl-C held back while the folders are renamed (it arrives right after), so the user's
    folder is never left half moved."""
    blockable = hasattr(signal, "pthread_sigmask") and threading.current_thread() is threading.main_thread()
    if blockable:
        signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        yield
    finally:
        if blockable:
            signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})


@dataclass
class ReportFolder:
    """Where a run writes (``staging``) and where its report goes (``target``)."""

    target: Path
    staging: Path
    #: What :func:`claim` found in the previous report at ``target`` (every entry listed by
    #: its marker): what replacing it removes. ``None``: ``target`` was new or empty.
    previous: Optional[List[str]] = None
    #: The report is in place at ``target``.
    published: bool = field(default=False)

    def publish(self, warn: Callable[[str], None]) -> None:
        """Writes the marker and moves the staging folder to ``target``, replacing the previous
        report found by :func:`claim`; ``warn`` hears of anything kept that was not expected.
        A target changed during the run in a way that does not allow this is a
        :class:`PublishError`, and the new report stays in the staging folder."""
        written = _entries(self.staging)
        (self.staging / MARKER).write_text(json.dumps({"kind": _KIND, "files": written}, indent=1))
        with _uninterrupted():
            self._move_into_place(warn)
            self.published = True  # before a held-back Ctrl-C arrives

    def _move_into_place(self, warn: Callable[[str], None]) -> None:
        kept = f"the new report is kept in {str(self.staging)!r}"
        try:
            info: Optional[os.stat_result] = os.lstat(self.target)
        except FileNotFoundError:
            info = None
        if info is None or self.previous is None:
            # rename(2) replaces an empty folder atomically and fails on anything else, so a
            # file the user put into the empty target meanwhile is never lost.
            try:
                os.rename(self.staging, self.target)
            except OSError as e:
                raise PublishError(f"output folder {str(self.target)!r} changed during the run ({e.strerror}): {kept}") from None
            return
        if not stat.S_ISDIR(info.st_mode):
            raise PublishError(f"output folder {str(self.target)!r} is no longer a folder: {kept}")
        aside = Path(tempfile.mkdtemp(dir=self.target.parent, prefix=ASIDE_PREFIX))
        old = aside / "report"
        os.rename(self.target, old)
        try:
            os.rename(self.staging, self.target)
        except OSError as e:
            os.rename(old, self.target)
            aside.rmdir()
            raise PublishError(f"output folder {str(self.target)!r} could not be replaced ({e.strerror}): {kept}") from None
        if _remove_checked(old, self.previous):
            aside.rmdir()
        else:
            warn(f"files that were not in the previous report when the run started are kept in {str(old)!r}")

    def discard(self) -> None:
        """Removes the staging folder: everything in it is this run's."""
        shutil.rmtree(self.staging, ignore_errors=True)


def _staging_mode(target_info: Optional[os.stat_result]) -> int:
    """The report folder's permissions: an existing empty folder's own, otherwise what the
    umask gives a new folder (``mkdtemp`` makes it 0700)."""
    if target_info is not None:
        return stat.S_IMODE(target_info.st_mode)
    umask = os.umask(0)
    os.umask(umask)
    return 0o777 & ~umask


def claim(target: Path, overwrite: bool, error: Type[Exception]) -> ReportFolder:
    """Checks that the run may write its report to ``target`` and makes its staging folder;
    ``error`` says why not (the message names the folder and what to do)."""
    # Absolute without resolving links: '.' and 'a/..' get a real name and parent.
    target = Path(os.path.abspath(target))
    name = f"output folder {str(target)!r}"
    cwd = Path(os.getcwd())
    if target == cwd or target in cwd.parents:
        raise error(f"{name} is the current folder or holds it: give a new folder (e.g. {str(target / 'zerog-bench-report')!r})")
    try:
        info: Optional[os.stat_result] = os.lstat(target)
    except FileNotFoundError:
        info = None
    except OSError as e:
        raise error(f"{name} is not writable: {e.strerror or e}") from None
    previous = None
    if info is not None:
        if stat.S_ISLNK(info.st_mode):
            raise error(f"{name} is a symbolic link: give the folder it points to, zerog does not follow links")
        if not stat.S_ISDIR(info.st_mode):
            raise error(f"{name} exists and is not a folder")
        if os.path.ismount(target):
            raise error(f"{name} is a mount point: give a folder inside it")
        try:
            entries = _entries(target)
        except OSError as e:
            raise error(f"{name} cannot be read ({e.strerror or e}), so zerog cannot tell what is in it") from None
        if entries:
            listed = _listed(target)
            if listed is None:
                raise error(
                    f"{name} is not empty and is not a zerog bench report (it has no {MARKER}): "
                    "zerog writes a report only into a new or empty folder or over one of its own; "
                    "choose another --out"
                )
            foreign = _foreign(target, entries, listed)
            if foreign:
                raise error(
                    f"{name} holds a zerog report and files zerog did not write ({_names(foreign)}): "
                    "move them out or choose another --out"
                )
            if not overwrite:
                raise error(f"{name} holds a previous zerog bench report: pass --overwrite to replace it, or choose another --out")
            previous = entries
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        staging = Path(tempfile.mkdtemp(dir=target.parent, prefix=STAGING_PREFIX))
        os.chmod(staging, _staging_mode(info))
    except OSError as e:
        raise error(f"{name} is not writable: {e.strerror or e}") from None
    return ReportFolder(target=target, staging=staging, previous=previous)
