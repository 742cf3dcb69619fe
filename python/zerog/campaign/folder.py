"""A campaign's folder. The bench's rules for a user's files hold (see
:mod:`zerog.bench.report_folder`, whose checks it reuses): a new campaign goes only into a
new or empty folder, never through a link, never the current folder or a mount point. Unlike
a bench report it is written while the campaign runs (each run as it finishes, so nothing is
lost), so it is made at once, with a marker saying it is a zerog campaign; ``--resume`` is
the one way to write into an existing folder, and only into one with that marker."""

from __future__ import annotations

import json
import os
import stat
from pathlib import Path
from typing import Any, Dict, Optional

from ..bench.report_folder import MARKER as BENCH_MARKER
from ..bench.report_folder import claim
from .options import CampaignError

MARKER = ".zerog-campaign.json"
_KIND = "zerog campaign"
#: What the campaign keeps to continue: the identified arm, the trajectory and the gains.
STATE = "campaign.json"


def is_campaign(folder: Path) -> bool:
    marker = folder / MARKER
    try:
        info = os.lstat(marker)
        if not stat.S_ISREG(info.st_mode) or info.st_size > 2**16:
            return False
        return bool(json.loads(marker.read_text()).get("kind") == _KIND)
    except (OSError, ValueError, AttributeError):
        return False


def open_folder(out: Path, resume: bool) -> Path:
    """The campaign's folder, checked: a new one made (``resume`` False), or an existing
    campaign to continue."""
    target = Path(os.path.abspath(out))
    name = f"output folder {str(target)!r}"
    if resume:
        try:
            info = os.lstat(target)
        except FileNotFoundError:
            raise CampaignError(f"{name} does not exist: --resume continues a campaign, drop it to start one") from None
        except OSError as e:
            raise CampaignError(f"{name} cannot be read: {e.strerror or e}") from None
        if stat.S_ISLNK(info.st_mode):
            raise CampaignError(f"{name} is a symbolic link: give the folder it points to, zerog does not follow links")
        if not stat.S_ISDIR(info.st_mode) or not is_campaign(target):
            raise CampaignError(f"{name} is not a zerog campaign (it has no {MARKER}): --resume continues only a campaign")
        _check_own_entries(target)
        return target
    if target.is_dir() and not target.is_symlink() and is_campaign(target):
        raise CampaignError(f"{name} holds a zerog campaign: pass --resume to continue it, or choose another --out")
    if target.is_dir() and not target.is_symlink() and (target / BENCH_MARKER).exists():
        raise CampaignError(f"{name} holds a zerog bench report: a campaign goes into a new or empty folder; choose another --out")
    folder = claim(target, False, CampaignError)
    try:
        (folder.staging / MARKER).write_text(json.dumps({"kind": _KIND, "version": 1}))
        # rename(2) replaces only a missing or empty folder: a file put there meanwhile is kept.
        os.rename(folder.staging, folder.target)
    except OSError as e:
        folder.discard()
        raise CampaignError(f"{name} changed while the campaign started ({e.strerror or e}): choose another --out") from None
    return folder.target


#: A campaign's state is the URDF text, the identified parameters and the gains: far below this.
_STATE_MAX_BYTES = 2**28
#: What a state holds, each a JSON object.
_STATE_PARTS = ("options", "basis", "tuning", "identification")


#: What a campaign writes into its folder: files, and folders of files.
_OWN_FILES = (STATE, STATE + ".part", "results.csv", "report.md", "summary.json")
_OWN_FOLDERS = ("identification", "records", "figures")


def _check_own_entries(folder: Path) -> None:
    """Every name a resumed campaign writes to is what it wrote there (a regular file, or a
    real folder of regular files), never a link or a FIFO put there since: the campaign
    writes only inside its own folder, and never waits on a pipe."""

    def refuse(path: Path, what: str) -> None:
        raise CampaignError(
            f"{str(path)!r} is {what}, not what the campaign wrote there: move it out of the campaign folder to --resume"
        )

    for name in _OWN_FILES + _OWN_FOLDERS:
        path = folder / name
        try:
            mode = os.lstat(path).st_mode
        except FileNotFoundError:
            continue
        if stat.S_ISLNK(mode):
            refuse(path, "a symbolic link")
        if name in _OWN_FILES and not stat.S_ISREG(mode):
            refuse(path, "not a regular file")
        if name in _OWN_FOLDERS:
            if not stat.S_ISDIR(mode):
                refuse(path, "not a folder")
            for entry in os.scandir(path):
                if entry.is_symlink():
                    refuse(Path(entry.path), "a symbolic link")
                if not entry.is_file(follow_symlinks=False):
                    refuse(Path(entry.path), "not a regular file")


def read_state(folder: Path) -> Optional[Dict[str, Any]]:
    """The campaign's state (``None``: it was interrupted before its identification was
    kept); a state that is not the one the campaign wrote is a :class:`CampaignError`."""
    path = folder / STATE
    damaged = f"{str(path)!r} is not the state this campaign wrote"
    try:
        info = os.lstat(path)
    except FileNotFoundError:
        return None
    except OSError as e:
        raise CampaignError(f"{str(path)!r} cannot be read ({e.strerror or e}): the campaign cannot continue") from None
    if not stat.S_ISREG(info.st_mode):
        raise CampaignError(f"{damaged} (it is not a regular file; a link is not followed): the campaign cannot continue")
    if info.st_size > _STATE_MAX_BYTES:
        raise CampaignError(f"{damaged} (it has {info.st_size} bytes): the campaign cannot continue")
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError, RecursionError) as e:
        raise CampaignError(f"{str(path)!r} cannot be read ({_first_line(e)}): the campaign cannot continue; start a new one") from None
    if not isinstance(data, dict) or not all(isinstance(data.get(k), dict) for k in _STATE_PARTS):
        raise CampaignError(f"{damaged} (it lacks {', '.join(_STATE_PARTS)}): the campaign cannot continue; start a new one")
    return data


def _first_line(error: BaseException) -> str:
    return (str(error).strip().splitlines() or [type(error).__name__])[0]


def write_state(folder: Path, state: Dict[str, Any]) -> None:
    path = folder / STATE
    temporary = folder / (STATE + ".part")
    with open(temporary, "w") as f:
        f.write(json.dumps(state, indent=1))
        f.flush()
        os.fsync(f.fileno())
    os.replace(temporary, path)
