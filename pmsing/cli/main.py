"""Entry point of the ``pmsing`` command: subcommand dispatch and error reporting.

Errors that pmsing raises on purpose (:class:`pmsing.PmsingError`) become one line on stderr and
exit status 1; usage errors exit with argparse's status 2.
"""

from __future__ import annotations

import argparse
import sys
from typing import Optional, Sequence

from .. import __version__
from ..exceptions import PmsingError
from . import inspect_command, plan_command, simulate_command, verify_command, view_command
from .arguments import join_negative_values

DESCRIPTION = "pmsing: path tracking of parallel manipulators through force singularities."

SUBCOMMANDS = (inspect_command, verify_command, plan_command, simulate_command, view_command)


EPILOG = """examples:
  pmsing demo
  pmsing inspect robots/planar_2rpr.urdf --x 0.5601,0 --json
  pmsing verify robots/planar_2rpr.urdf --path thesis:2 --plot path2.png
  pmsing plan robots/planar_2rpr.urdf --path thesis:2 --method time-optimal --margin 0.25 --out t.json
  pmsing check robots/planar_2rpr.urdf --path thesis:2 --trajectory t.json
  pmsing simulate robots/planar_2rpr.urdf --path thesis:2 --trajectory t.json --controller modified --mass-scale 1.1
  pmsing animate robots/planar_2rpr.urdf --path thesis:2 --trajectory t.json --simulate --html motion.html

Every subcommand takes --json; 'pmsing COMMAND --help' describes its options."""


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="pmsing", description=DESCRIPTION, epilog=EPILOG,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--version", action="version", version=f"pmsing {__version__}")
    subparsers = parser.add_subparsers(title="subcommands", metavar="COMMAND")
    for module in SUBCOMMANDS:
        module.add_parser(subparsers)
    return parser


def main(argv: Optional[Sequence[str]] = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    parser = build_parser()
    args = parser.parse_args(join_negative_values(argv))
    if not hasattr(args, "run"):
        parser.print_help()
        return 2
    try:
        return int(args.run(args))
    except PmsingError as exc:
        print(f"pmsing: error: {exc}", file=sys.stderr)
        return 1
    except argparse.ArgumentTypeError as exc:
        print(f"pmsing: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("pmsing: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
