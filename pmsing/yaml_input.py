"""Untrusted YAML (path files, robot specs, Gepetto ``robot.yaml``): plain data only, bounded.

``yaml.SafeLoader`` builds no Python objects; on top of it anchors and aliases are refused (a few
hundred bytes of aliases can expand to gigabytes: the "billion laughs"), and the document is bounded
in nodes and depth. PyYAML is imported on first use only.
"""

from __future__ import annotations

import functools
from typing import Any

from .exceptions import PmsingError

#: Largest accepted number of YAML nodes and nesting depth.
MAX_YAML_NODES = 200_000
MAX_YAML_DEPTH = 32


class _Refused(Exception):
    """Raised inside the loader; turned into the caller's error class with the file's name."""


@functools.lru_cache(maxsize=1)
def _strict_loader():
    import yaml

    class StrictLoader(yaml.SafeLoader):
        def compose_node(self, parent, index):  # type: ignore[override]
            if self.check_event(yaml.AliasEvent) or getattr(self.peek_event(), "anchor", None):
                mark = self.peek_event().start_mark
                raise _Refused(f"YAML anchors and aliases are not accepted (line {mark.line + 1})")
            self._nodes = getattr(self, "_nodes", 0) + 1
            self._depth = getattr(self, "_depth", 0) + 1
            try:
                if self._nodes > MAX_YAML_NODES:
                    raise _Refused(f"more than {MAX_YAML_NODES} YAML nodes")
                if self._depth > MAX_YAML_DEPTH:
                    raise _Refused(f"YAML nested deeper than {MAX_YAML_DEPTH} levels")
                return super().compose_node(parent, index)
            finally:
                self._depth -= 1

    return StrictLoader


def load_yaml(stream, name: str, error: type[PmsingError]) -> Any:
    """One YAML document as plain data; any problem is ``error`` with the file's name, one line."""
    import yaml

    try:
        return yaml.load(stream, Loader=_strict_loader())  # noqa: S506 - a SafeLoader subclass
    except _Refused as exc:
        raise error(f"{name}: {exc}") from None
    except yaml.YAMLError as exc:
        where = getattr(exc, "problem_mark", None)
        at = f" at line {where.line + 1}" if where is not None else ""
        raise error(f"{name}: not valid YAML{at} (only plain data is accepted)") from None
    except RecursionError:
        raise error(f"{name}: YAML nested too deeply") from None
