"""The ``zerog`` command: ``zerog bench …`` runs the comparison bench (see ``zerog bench
--help``), ``zerog campaign …`` the robustness campaign (``zerog campaign --help``)."""

from __future__ import annotations

import sys
from typing import List, Optional

USAGE = (
    "usage: zerog bench [options]      (zerog bench --help for the options)\n"
    "       zerog campaign [options]   (zerog campaign --help for the options)"
)


def main(argv: Optional[List[str]] = None) -> int:
    args = sys.argv[1:] if argv is None else argv
    if not args or args[0] in ("-h", "--help"):
        print(USAGE)
        return 0 if args else 2
    if args[0] == "bench":
        try:
            from .bench import main as bench_main
        except ImportError as e:
            print(f"zerog bench needs the bench extras (pip install 'zerog[bench]'): {e}", file=sys.stderr)
            return 2
        return bench_main(args[1:])
    if args[0] == "campaign":
        try:
            from .campaign import main as campaign_main
        except ImportError as e:
            print(f"zerog campaign needs the campaign extras (pip install 'zerog[campaign]'): {e}", file=sys.stderr)
            return 2
        return campaign_main(args[1:])
    print(f"zerog: unknown command {args[0]!r}\n{USAGE}", file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main())
