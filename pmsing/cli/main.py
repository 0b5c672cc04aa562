"""Entry point of the ``pmsing`` command: subcommand dispatch and error reporting.

Errors that pmsing raises on purpose (:class:`pmsing.PmsingError`) become one line on stderr and
exit status 1; an invalid option value is one line and status 2; an unknown or missing option shows
the subcommand's usage and status 2. Numpy's floating-point warnings are silenced (results are checked
for finiteness where they matter); anything unexpected is still one line, status 70, and never a
traceback (set ``PMSING_DEBUG=1`` to see it).
"""

from __future__ import annotations

import argparse
import importlib
import os
import re
import sys
import warnings
from typing import NoReturn, Optional, Sequence

from .. import __version__
from ..exceptions import PmsingError
from .commands import COMMANDS

DESCRIPTION = "pmsing: path tracking of parallel manipulators through force singularities."

#: A value that argparse would take for an option: a minus sign, then a digit or ".digit" ("-0.1,0.2",
#: "-1mm", "-3e-2"). No pmsing option looks like that, so such a token after an option is its value.
_NEGATIVE_VALUE = re.compile(r"-\.?\d")


def join_negative_values(argv: Sequence[str]) -> list[str]:
    """Rewrite ``--x -0.1,0.2`` as ``--x=-0.1,0.2`` (and ``--tolerance -1mm``, ``--margin -0.1``):
    argparse reads such a value as an option and reports "expected one argument" instead of the
    option's own range check."""
    out: list[str] = []
    i = 0
    while i < len(argv):
        token = argv[i]
        if (token.startswith("--") and "=" not in token and i + 1 < len(argv)
                and _NEGATIVE_VALUE.match(argv[i + 1])):
            out.append(f"{token}={argv[i + 1]}")
            i += 2
            continue
        out.append(token)
        i += 1
    return out


#: Exit status of an unexpected internal error (BSD's EX_SOFTWARE), and when the output's reader
#: went away (128 + SIGPIPE, as a shell reports a process killed by SIGPIPE).
EXIT_INTERNAL = 70
EXIT_BROKEN_PIPE = 141

EPILOG = """examples:
  pmsing demo
  pmsing inspect robots/planar_2rpr.urdf --x 0.5601,0 --json
  pmsing verify robots/planar_2rpr.urdf --path thesis:2 --plot path2.png
  pmsing plan robots/planar_2rpr.urdf --path thesis:2 --method time-optimal --margin 0.25 --out t.json
  pmsing check robots/planar_2rpr.urdf --path thesis:2 --trajectory t.json
  pmsing simulate robots/planar_2rpr.urdf --path thesis:2 --trajectory t.json --controller modified --mass-scale 1.1
  pmsing animate robots/planar_2rpr.urdf --path thesis:2 --trajectory t.json --simulate --html motion.html

Every subcommand takes --json; 'pmsing COMMAND --help' describes its options."""

#: argparse messages that mean the command line's shape is wrong: the usage helps there.
_USAGE_MESSAGES = ("unrecognized arguments", "the following arguments are required", "invalid choice",
                   "expected one argument", "ambiguous option", "not allowed with argument")


class Parser(argparse.ArgumentParser):
    """argparse with pmsing's error format: the usage only where the command line's shape is wrong,
    otherwise one line ``pmsing COMMAND: error: ...``; exit status 2 either way."""

    def error(self, message: str) -> NoReturn:
        if any(m in message for m in _USAGE_MESSAGES):
            self.print_usage(sys.stderr)
        self.exit(2, f"{self.prog}: error: {message}\n")


class _VersionAction(argparse.Action):
    """``--version``: pmsing's version and whether its compiled loops are in use (looked up only when
    asked, so that other commands do not import the analysis at start-up)."""

    def __init__(self, option_strings, dest=argparse.SUPPRESS, default=argparse.SUPPRESS, help=None):
        super().__init__(option_strings, dest, nargs=0, default=default,
                         help=help or "show the version (and whether the compiled loops are built) and exit")

    def __call__(self, parser, namespace, values, option_string=None):
        from ..analysis import compiled

        built = [name for name, f in (("boundary curves", compiled.walk), ("controllable sets", compiled.recurse),
                                      ("interpolation", compiled.stencil_sum), ("velocity limits", compiled.w_limits),
                                      ("control law", compiled.reference_at), ("trajectory timing", compiled.hermite),
                                      ("force checks", compiled.task_forces))
                 if f]
        loops = ("compiled loops: " + ", ".join(built)) if built else "pure Python: the compiled loops are not built or off"
        print(f"pmsing {__version__} ({loops})")
        parser.exit()


def build_parser(command: Optional[str] = None) -> Parser:
    """The command line's parser. With ``command``, only that subcommand's module is imported and its
    options defined (the others are listed by name and help); without, every subcommand is complete."""
    parser = Parser(prog="pmsing", description=DESCRIPTION, epilog=EPILOG,
                    formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--version", action=_VersionAction)
    subparsers = parser.add_subparsers(title="subcommands", metavar="COMMAND", dest="command",
                                       parser_class=Parser)
    wanted = list(COMMANDS) if command is None else [command] if command in COMMANDS else []
    modules = {COMMANDS[name][0] for name in wanted}
    for name, (module, help_text) in COMMANDS.items():
        if module in modules:
            importlib.import_module(f"{__package__}.{module}").add_parser(subparsers)
            modules.discard(module)
    for name, (_, help_text) in COMMANDS.items():  # listed only (their modules are not loaded)
        if name not in subparsers.choices:
            subparsers.add_parser(name, help=help_text)
    # Keep the table's order in the top-level help whatever order the modules registered in.
    subparsers._choices_actions.sort(key=lambda action: list(COMMANDS).index(action.dest))
    return parser


def _command_name(argv: Sequence[str]) -> Optional[str]:
    """The subcommand named on the command line: the first argument that is not an option."""
    return next((token for token in argv if not token.startswith("-")), None)


def main(argv: Optional[Sequence[str]] = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    parser = build_parser(_command_name(argv) or "")
    args, extra = parser.parse_known_args(join_negative_values(argv))
    if not hasattr(args, "run"):
        parser.print_help()
        return 2
    if extra:  # a misspelled flag: the subcommand's usage, not the top level's
        subparsers = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
        subparsers.choices[args.command].error(f"unrecognized arguments: {' '.join(extra)}")
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            return int(args.run(args))
    except PmsingError as exc:
        print(f"pmsing: error: {_one_line(exc)}", file=sys.stderr)
        return 1
    except argparse.ArgumentTypeError as exc:
        print(f"pmsing {args.command}: error: {_one_line(exc)}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("pmsing: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # the reader of our output went away (e.g. `| head`): nothing to say
        return EXIT_BROKEN_PIPE
    except MemoryError:
        print("pmsing: error: out of memory", file=sys.stderr)
        return 1
    except Exception as exc:  # noqa: BLE001 - the last line of defence: one line, never a traceback
        if os.environ.get("PMSING_DEBUG"):
            raise
        print(f"pmsing: internal error: {type(exc).__name__}: {_one_line(exc)} "
              "(please report it; PMSING_DEBUG=1 shows the traceback)", file=sys.stderr)
        return EXIT_INTERNAL


def entry() -> NoReturn:
    """The ``pmsing`` executable (and ``python -m pmsing``): :func:`main`, then exit at once.

    The process ends with ``os._exit`` after flushing stdout and stderr: tearing down the interpreter
    (freeing Pinocchio's and numpy's objects one by one) costs 40–100 ms and changes nothing — every
    file pmsing writes is complete and closed (atomic renames) and every server it started is stopped
    before :func:`main` returns. Library callers use :func:`main`, which returns normally.
    """
    status = main()
    try:
        sys.stdout.flush()
        sys.stderr.flush()
    except (BrokenPipeError, OSError):  # the reader went away: the output was not delivered
        status = status or 1
    os._exit(status)


def _one_line(exc: BaseException) -> str:
    text = " ".join(str(exc).split())
    return text if len(text) <= 600 else text[:597] + "..."


if __name__ == "__main__":
    entry()
