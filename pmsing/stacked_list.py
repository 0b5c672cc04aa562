"""A list of per-node objects that also carries their fields stacked over the nodes.

Batched consumers (rows, velocity limits, the s̈ table, the planner's interpolant) stack small
per-node arrays again and again; a :class:`StackedList` made by a batched producer carries the
arrays its items' fields are rows of. Any change of the list drops them, since they would no longer
match; a consumer falls back to stacking the items when they are absent.
"""

from __future__ import annotations

import dataclasses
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


def with_replaced(items: list, indices: list[int], fresh: list) -> list:
    """A copy of ``items`` with ``items[k]`` replaced by ``fresh[j]`` for the j-th k of ``indices``;
    a :class:`StackedList` carrying every field that both carry (rows of one shape), those rows
    replaced too — so a repair round's rows keep the arrays their unchanged nodes came with."""
    out = StackedList(items)
    for j, k in enumerate(indices):
        list.__setitem__(out, k, fresh[j])
    old = items.stacked if isinstance(items, StackedList) and items.stacked is not None else {}
    carried = {} if indices else dict(old)
    for name in old if indices else ():
        before, after = (x.field(name) if isinstance(x, StackedList) else None for x in (items, fresh))
        if before is None or after is None or before.shape[1:] != after.shape[1:] or before.dtype != after.dtype:
            continue
        merged = before.copy()
        merged[indices] = after
        carried[name] = merged
    out.stacked = carried or None
    return out


class BatchItem:
    """Mixin for a per-node dataclass made by a batched producer: the instance holds ``_batch``
    ({field: array with one row per node}) and its node ``_k``, and each field is taken from there
    when first read and kept in the instance — the very row view, the same object on every read and
    the same values an item made with its rows would have. The producer sets the fields it has as
    plain values; ``_GROUPS`` names fields read together (taken at once). Pickled as the plain
    dataclass ``_PLAIN`` with its own rows, never with the batch."""

    _GROUPS: dict = {}
    _PLAIN: type = object

    def __init_subclass__(cls, **kwargs):
        super().__init_subclass__(**kwargs)
        # A field with a default is a class attribute of the dataclass, which would answer the read
        # before __getattr__ is asked: shadowed here by a descriptor that asks it.
        for field in dataclasses.fields(cls._PLAIN) if dataclasses.is_dataclass(cls._PLAIN) else ():
            if hasattr(cls._PLAIN, field.name):
                setattr(cls, field.name, _FromBatch(field.name))

    def __getattr__(self, name: str):
        state = self.__dict__  # (only fields not yet taken arrive here)
        batch = state.get("_batch")
        if batch is None or name not in batch:
            raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")
        k = state["_k"]
        for field in self._GROUPS.get(name, (name,)):
            if field not in state:
                state[field] = batch[field][k]  # (into the dict: the frozen dataclass refuses setattr)
        return state[name]

    def __reduce__(self):
        plain = self._PLAIN
        return _rebuild, (plain, tuple(getattr(self, f.name) for f in dataclasses.fields(plain)))


class _FromBatch:
    """A non-data descriptor: the instance's own value once taken (its dict comes first), else the
    batch's row (:meth:`BatchItem.__getattr__`), else the dataclass's default."""

    def __init__(self, name: str) -> None:
        self.name = name

    def __get__(self, instance, owner=None):
        default = getattr((owner or type(instance))._PLAIN, self.name)
        if instance is None:
            return default
        try:
            return instance.__getattr__(self.name)
        except AttributeError:  # (not in the batch: the dataclass's default)
            return default


def _rebuild(plain: type, values: tuple):
    return plain(*values)
