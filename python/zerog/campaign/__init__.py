"""``zerog campaign``: which controller holds up on the arm a user really has.

The arm is identified once, as ``zerog bench`` does it; each controller's gains are tuned by
one rule (:mod:`zerog.campaign.tuning`); then N plants are drawn around the identified arm
from named scenario families (:mod:`zerog.campaign.scenarios`: payload, friction, armature,
delay, encoder, mass, all) and every controller runs on each of them, on the ground and in
space, on Ray (:mod:`zerog.campaign.executor`). Each run is a row of ``results.csv`` the
moment it finishes; ``--resume`` runs only what is missing. The report
(:mod:`zerog.campaign.report`) decides with paired statistics (:mod:`zerog.campaign.stats`).

Run ``zerog campaign --help`` (or ``python -m zerog.campaign``).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Any, Dict, List, Optional

from ..bench import _one_line, _OneLineParser
from ..bench.gains import controller_name
from .campaign import CampaignResult, run_campaign
from .folder import STATE, is_campaign, read_state
from .options import CampaignError, CampaignOptions
from .scenarios import FAMILIES, ScenarioError, scenario_names

__all__ = ["CampaignError", "CampaignOptions", "CampaignResult", "main", "run_campaign"]

#: The options a resumed campaign takes from its folder when the command line leaves them out.
_RESUMED = {"duration": "duration", "seed": "seed", "controllers": "controllers", "urdf": "urdf", "base": "base",
            "tip": "tip", "gains": "gains", "rated_payload": "rated_payload",
            "excitation_iterations": "excitation_iterations", "excitation_fundamental": "excitation_fundamental",
            "bandwidths": "bandwidths"}
_DEFAULTS = CampaignOptions()


def _parser() -> argparse.ArgumentParser:
    p = _OneLineParser(
        prog="zerog campaign",
        description="Identify the arm once, tune every controller by one rule, then run each controller on the ground "
        "and in space on N plants drawn around the identified arm (payload, friction, armature, delay, encoder, mass "
        "errors), on Ray, and say which controller holds up, with 95 %% confidence where the plants resolve it.",
    )
    p.add_argument("--plants", type=int, default=_DEFAULTS.plants, help="plants per scenario (default 25)")
    p.add_argument("--scenarios", default=",".join(FAMILIES), help=f"comma-separated families (default: {','.join(FAMILIES)})")
    p.add_argument("--duration", type=float, help="test trajectory duration [s] (default 10)")
    p.add_argument("--controllers", help="comma-separated controllers (pd_plus, variable_structure, cascaded_pd_plus, computed_torque, or pd+, vs, cascade, ct); default: all")
    p.add_argument("--gains", help="a TOML or JSON gains file: a controller's section fixes its gains (see zerog.bench.gains)")
    p.add_argument("--out", default=str(_DEFAULTS.out), help="campaign folder (default ./zerog-campaign): a new or empty folder, or a campaign with --resume")
    p.add_argument("--seed", type=int, help="random seed: the same seed draws the same plants (default 0)")
    p.add_argument("--resume", action="store_true", help="continue the campaign in --out: run only the runs its results.csv lacks")
    p.add_argument("--address", help="join this Ray cluster (host:port or 'auto') instead of starting a local Ray")
    p.add_argument("--workers", type=int, help="local Ray workers (default: every core)")
    p.add_argument("--urdf", help="the arm's URDF (default: the embedded KUKA KR 210)")
    p.add_argument("--base", help="base link of the chain")
    p.add_argument("--tip", help="tip link of the chain")
    p.add_argument("--rated-payload", type=float, help="heaviest payload of the payload family [kg] (default: 210 for the KR 210, else a tenth of the arm's moving mass)")
    p.add_argument("--excitation-iterations", type=int, help="iterations of the identification's excitation design (default 150)")
    p.add_argument("--excitation-fundamental", type=float, help="fundamental of the excitation [rad/s] (default 0.5)")
    p.add_argument("--no-figures", action="store_true", help="tables only")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    return p


def _options(args: argparse.Namespace) -> CampaignOptions:
    given: Dict[str, Any] = {
        "duration": args.duration, "seed": args.seed, "urdf": args.urdf, "base": args.base, "tip": args.tip,
        "gains": args.gains, "rated_payload": args.rated_payload, "excitation_iterations": args.excitation_iterations,
        "excitation_fundamental": args.excitation_fundamental,
        "controllers": None if args.controllers is None else [controller_name(c) for c in args.controllers.split(",") if c.strip()],
        "bandwidths": None,  # not an option: the tuning's grid, a resumed campaign keeps its own
    }
    if args.resume and is_campaign(Path(args.out)):
        state = read_state(Path(args.out))
        if state is not None:
            for key, stored in _RESUMED.items():
                if given[key] is None:
                    if stored not in state["options"]:
                        raise CampaignError(f"{str(Path(args.out) / STATE)!r} is not the state this campaign wrote (no option {stored!r})")
                    given[key] = state["options"][stored]
    values = {k: v for k, v in given.items() if v is not None}
    if "bandwidths" in values:
        values["bandwidths"] = tuple(values["bandwidths"])
    return CampaignOptions(
        plants=args.plants,
        scenarios=scenario_names(args.scenarios),
        out=args.out,
        resume=args.resume,
        address=args.address,
        workers=args.workers,
        figures=not args.no_figures,
        progress_bar=not args.no_progress,
        **values,
    )


def main(argv: Optional[List[str]] = None) -> int:
    args = _parser().parse_args(argv)
    try:
        options = _options(args)
    except (ValueError, TypeError, ScenarioError) as e:
        print(f"zerog campaign: {_one_line(str(e))}", file=sys.stderr)
        return 2
    start = time.perf_counter()
    try:
        result = run_campaign(options, progress=lambda line: print(line, flush=True))
    except CampaignError as e:
        print(f"zerog campaign: {_one_line(str(e))}", file=sys.stderr)
        return 2
    except ImportError as e:
        print(f"zerog campaign needs the campaign extras (pip install 'zerog[campaign]'): {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"zerog campaign: interrupted; {_kept(Path(options.out))}", file=sys.stderr)
        return 130
    except OSError as e:
        print(f"zerog campaign: cannot write to {str(options.out)!r} ({e.strerror or e}); --resume continues", file=sys.stderr)
        return 2
    except MemoryError as e:
        print(f"zerog campaign: out of memory ({_one_line(str(e))}); {_kept(Path(options.out))}", file=sys.stderr)
        return 2
    print(f"done: {result.ran} runs in {time.perf_counter() - start:.0f} s ({len(result.rows)} in the table)")
    for warning in result.warnings:
        print(f"warning: {warning}")
    print(result.summary["verdict"])
    print(f"report: {result.report_path}")
    return 0


def _kept(out: Path) -> str:
    """What an interrupted campaign left in ``out``, and how to go on."""
    if not is_campaign(out):
        # Interrupted before anything was kept: the folder it made is removed again.
        return f"nothing was kept, {str(out)!r} is as it was: run the command again to start"
    return f"every finished run is in {str(out)!r}: --resume continues"
