"""The report folder of a bench run, and the one rule for it: zerog never deletes or
overwrites a file it did not write.

A run writes into a fresh staging folder beside ``--out`` and moves it into place whole when
it has finished, so an interrupted or failed run leaves ``--out`` as it was. ``--out`` may be
a new path or an empty folder; a folder that holds a previous zerog report (it has the
:data:`MARKER` file, listing what that run wrote) is replaced only when the user asks for it
(``overwrite``), and only if it holds nothing but what the marker lists. Symbolic links are
never followed: a link as ``--out`` or inside an old report is refused, so nothing outside
``--out`` is ever touched.
"""

from __future__ import annotations

import json
import os
import shutil
import stat
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, List, Optional, Set, Type

#: The file that marks a folder as a zerog bench report, with the list of what the run wrote.
MARKER = ".zerog-bench-report.json"
_KIND = "zerog bench report"
#: How many foreign names an error lists before "and N more".
_SHOWN = 5


def _entries(folder: Path) -> List[str]:
    """Every path below ``folder``, relative to it (folders end with ``/``), links not followed."""
    found: List[str] = []
    for root, dirs, files in os.walk(folder, followlinks=False):
        rel = Path(root).relative_to(folder)
        for d in dirs:
            path = Path(root) / d
            # os.walk lists a link to a folder among the folders: it is an entry, not a tree.
            found.append(str(rel / d) + ("" if path.is_symlink() else "/"))
        found.extend(str(rel / f) for f in files)
    return sorted(e[2:] if e.startswith("./") else e for e in found)


def _listed(folder: Path) -> Optional[Set[str]]:
    """What the marker of ``folder`` says zerog wrote there; ``None`` when it has no marker
    (or one zerog did not write: not a regular file, not the marker's JSON)."""
    marker = folder / MARKER
    try:
        if not stat.S_ISREG(os.lstat(marker).st_mode):
            return None
        data = json.loads(marker.read_text())
    except (OSError, ValueError):
        return None
    if not isinstance(data, dict) or data.get("kind") != _KIND or not isinstance(data.get("files"), list):
        return None
    return {str(f) for f in data["files"]} | {MARKER}


def _foreign(folder: Path, listed: Set[str]) -> List[str]:
    """The entries of ``folder`` its marker does not list, or not as the kind it lists them
    (a link where a file or folder was written)."""
    foreign = []
    for entry in _entries(folder):
        path = folder / entry.rstrip("/")
        if entry not in listed or path.is_symlink() or not (path.is_dir() or stat.S_ISREG(os.lstat(path).st_mode)):
            foreign.append(entry)
    return foreign


def _names(entries: List[str]) -> str:
    more = f" and {len(entries) - _SHOWN} more" if len(entries) > _SHOWN else ""
    return ", ".join(repr(e) for e in entries[:_SHOWN]) + more


@dataclass
class ReportFolder:
    """Where a run writes (``staging``) and where its report goes (``target``)."""

    target: Path
    staging: Path
    #: ``target`` held a previous report, to be replaced when the run is published.
    replaces: bool

    def publish(self, warn: Callable[[str], None]) -> None:
        """Writes the marker and moves the staging folder to ``target``. A previous report is
        moved aside first and then only its listed files are removed; anything that appeared in
        it meanwhile stays, in a folder that ``warn`` names."""
        written = _entries(self.staging)
        (self.staging / MARKER).write_text(json.dumps({"kind": _KIND, "files": written}, indent=1))
        if not self.replaces:
            # rename(2) replaces an empty folder atomically and fails on a non-empty one, so
            # a file the user put into the empty target meanwhile is never lost.
            os.rename(self.staging, self.target)
            return
        aside = Path(tempfile.mkdtemp(dir=self.target.parent, prefix=f".{self.target.name}.zerog-old-"))
        os.rename(self.target, aside / "report")
        os.rename(self.staging, self.target)
        old = aside / "report"
        listed = _listed(old) or set()
        for entry in sorted(listed, key=lambda e: e.rstrip("/").count("/"), reverse=True):
            path = old / entry.rstrip("/")
            try:
                kind = os.lstat(path).st_mode
                if entry.endswith("/") and stat.S_ISDIR(kind):
                    path.rmdir()  # only when empty: what the user added keeps its folder
                elif not entry.endswith("/") and stat.S_ISREG(kind):
                    path.unlink()
            except OSError:
                pass  # gone already, or a folder the user added to: kept
        try:
            old.rmdir()
            aside.rmdir()
        except OSError:
            warn(f"files added to the previous report while this run ran are kept in {str(old)!r}")

    def discard(self) -> None:
        """Removes the staging folder: everything in it is this run's."""
        shutil.rmtree(self.staging, ignore_errors=True)


def claim(target: Path, overwrite: bool, error: Type[Exception]) -> ReportFolder:
    """Checks that the run may write its report to ``target`` and makes its staging folder;
    ``error`` says why not (the message names the folder and what to do)."""
    name = f"output folder {str(target)!r}"
    try:
        info: Optional[os.stat_result] = os.lstat(target)
    except FileNotFoundError:
        info = None
    except OSError as e:
        raise error(f"{name} is not writable: {e.strerror or e}") from None
    replaces = False
    if info is not None:
        if stat.S_ISLNK(info.st_mode):
            raise error(f"{name} is a symbolic link: give the folder it points to, zerog does not follow links")
        if not stat.S_ISDIR(info.st_mode):
            raise error(f"{name} exists and is not a folder")
        if any(target.iterdir()):
            listed = _listed(target)
            if listed is None:
                raise error(
                    f"{name} is not empty and is not a zerog bench report (it has no {MARKER}): "
                    "zerog writes a report only into a new or empty folder or over one of its own; "
                    "choose another --out"
                )
            foreign = _foreign(target, listed)
            if foreign:
                raise error(
                    f"{name} holds a zerog report and files zerog did not write ({_names(foreign)}): "
                    "move them out or choose another --out"
                )
            if not overwrite:
                raise error(f"{name} holds a previous zerog bench report: pass --overwrite to replace it, or choose another --out")
            replaces = True
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        staging = Path(tempfile.mkdtemp(dir=target.parent, prefix=f".{target.name}.zerog-staging-"))
    except OSError as e:
        raise error(f"{name} is not writable: {e.strerror or e}") from None
    return ReportFolder(target=target, staging=staging, replaces=replaces)
