"""``python -m pmsing``: the command line (see :func:`pmsing.cli.main.entry`)."""

from .cli.main import entry

entry()
