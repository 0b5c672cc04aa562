"""A list of per-node objects that also carries their fields stacked over the nodes.

Batched consumers (rows, velocity limits, the s̈ table, the planner's interpolant) stack small
per-node arrays again and again; a :class:`StackedList` made by a batched producer carries the
arrays its items' fields are rows of. Any change of the list drops them, since they would no longer
match; a consumer falls back to stacking the items when they are absent.
"""

from __future__ import annotations

from typing import Optional


class StackedList(list):
    """A list with ``stacked``: {field name: array with one row per item}, or None."""

    stacked: Optional[dict] = None

    def field(self, name: str):
        """The stacked array of ``name`` if it is carried and matches the list, else None."""
        stacked = self.stacked
        if stacked is None or name not in stacked or stacked[name].shape[0] != len(self):
            return None
        return stacked[name]


def _dropping_stacked(name: str):
    method = getattr(list, name)

    def changed(self, *args, **kwargs):
        self.stacked = None
        return method(self, *args, **kwargs)

    changed.__name__ = name
    return changed


for _name in ("__setitem__", "__delitem__", "__iadd__", "__imul__", "append", "extend", "insert", "pop", "remove",
              "clear", "sort", "reverse"):
    setattr(StackedList, _name, _dropping_stacked(_name))
del _name


def stacked_field(items, name: str, build):
    """``items``' stacked ``name`` when they carry it (a :class:`StackedList`), else ``build()``."""
    found = items.field(name) if isinstance(items, StackedList) else None
    return build() if found is None else found
