"""A campaign's options and their checks: every problem is a :class:`CampaignError` of one
line, found before any long work (the bench's own checks cover the URDF, the gains file,
the controllers and the identification's numbers)."""

from __future__ import annotations

import re
import reprlib
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Optional, Sequence, Tuple

from ..bench.gains import CONTROLLERS
from ..bench.pipeline import MAX_DURATION, BenchError, _as_path, _check_number, _is_int
from .scenarios import FAMILIES
from .tuning import BANDWIDTHS


class CampaignError(BenchError):
    """An input the campaign cannot use; the message is one line naming it."""


#: More plants per scenario than this is a typo: 10 000 plants resolve a 1 % effect.
MAX_PLANTS = 10_000
#: Seeds are below this (the bench's bound: a seed is a signed 64-bit integer).
SEEDS = 2**63
#: A Ray address as ``ray.init`` takes it: ``auto``, or a host and a port, optionally ``ray://``.
_ADDRESS = re.compile(r"(?:ray://)?(?:\[[0-9A-Fa-f:.]+\]|[A-Za-z0-9._-]+):([0-9]{1,5})")
#: More workers than this is not one machine's cores.
MAX_WORKERS = 4096


@dataclass
class CampaignOptions:
    """What a user chooses (the command line's options)."""

    plants: int = 25
    scenarios: Sequence[str] = FAMILIES
    duration: float = 10.0
    controllers: Sequence[str] = CONTROLLERS
    gains: Optional[Path] = None
    out: Path = Path("zerog-campaign")
    seed: int = 0
    #: Continue the campaign in ``out``: run only what its results table lacks.
    resume: bool = False
    #: An existing Ray cluster to join; ``None``: a local Ray instance.
    address: Optional[str] = None
    #: Ray workers of the local instance (``None``: every core).
    workers: Optional[int] = None
    urdf: Optional[Path] = None
    base: Optional[str] = None
    tip: Optional[str] = None
    #: The heaviest payload of the ``payload`` family [kg] (``None``: 210 kg for the default
    #: KR 210, a tenth of the arm's moving mass otherwise).
    rated_payload: Optional[float] = None
    excitation_iterations: int = 150
    excitation_fundamental: float = 0.5
    figures: bool = True
    #: Run on Ray (False: in this process, one run after the other).
    use_ray: bool = True
    #: The tuning's bandwidths [rad/s].
    bandwidths: Tuple[float, ...] = field(default=BANDWIDTHS)
    #: Show a progress bar (tqdm) on the terminal.
    progress_bar: bool = True


def check(options: CampaignOptions) -> CampaignOptions:
    """``options`` with its paths as :class:`Path`, or the first problem as a
    :class:`CampaignError`."""
    try:
        o = replace(
            options,
            urdf=None if options.urdf is None else _as_path(options.urdf, "URDF"),
            gains=None if options.gains is None else _as_path(options.gains, "gains file"),
            out=_as_path(options.out, "output folder"),
        )
    except BenchError as e:
        raise CampaignError(str(e)) from None
    # The bench's own bound, checked here before the campaign's folder is made.
    if not _is_int(o.seed) or not 0 <= o.seed < SEEDS:
        raise CampaignError(f"seed: expected an integer in [0, 2^63), got {reprlib.repr(o.seed)}")
    if not _is_int(o.plants) or not 1 <= o.plants <= MAX_PLANTS:
        raise CampaignError(f"plants: expected an integer from 1 to {MAX_PLANTS}, got {reprlib.repr(o.plants)}")
    if not o.scenarios or any(s not in FAMILIES for s in o.scenarios) or len(set(o.scenarios)) != len(o.scenarios):
        raise CampaignError(f"scenarios: expected some of {', '.join(FAMILIES)}, each once, got {list(o.scenarios)}")
    if len(set(o.controllers)) != len(o.controllers) or not o.controllers or any(c not in CONTROLLERS for c in o.controllers):
        raise CampaignError(f"controllers: expected some of {', '.join(CONTROLLERS)}, each once, got {list(o.controllers)}")
    _check(lambda: _check_number("duration", o.duration, 1.0, MAX_DURATION, "s"))
    if o.workers is not None and (not _is_int(o.workers) or not 1 <= o.workers <= MAX_WORKERS):
        raise CampaignError(f"workers: expected an integer from 1 to {MAX_WORKERS}, got {reprlib.repr(o.workers)}")
    if o.address is not None and not _is_address(o.address):
        raise CampaignError(
            f"address: expected a Ray cluster address (host:port, ray://host:port, or 'auto'), got {reprlib.repr(o.address)}"
        )
    if o.address is not None and o.workers is not None:
        raise CampaignError("workers: a cluster (--address) has the workers it has; give --workers only for a local campaign")
    if o.rated_payload is not None:
        _check(lambda: _check_number("rated payload", o.rated_payload, 1e-3, 1e6, "kg"))
    if not o.bandwidths or not all(isinstance(w, (int, float)) and 0.1 <= w <= 3141.0 for w in o.bandwidths):
        raise CampaignError(f"bandwidths: expected numbers in [0.1, 3141] rad/s, got {list(o.bandwidths)}")
    if not isinstance(o.resume, bool):
        raise CampaignError(f"resume: expected True or False, got {reprlib.repr(o.resume)}")
    return o


def _check(test: Any) -> None:
    try:
        test()
    except BenchError as e:
        raise CampaignError(str(e)) from None


def _is_address(address: Any) -> bool:
    """``address`` has the form of a Ray cluster's address (whether it answers is known only
    when the campaign joins it)."""
    if not isinstance(address, str):
        return False
    if address == "auto":
        return True
    found = _ADDRESS.fullmatch(address)
    return found is not None and 1 <= int(found.group(1)) <= 65535
