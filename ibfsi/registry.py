"""Registries: the extension seam where a case's choices become objects.

A :class:`Registry` maps the allowed values of one case key (``body.shape``,
``fluid.initial``, ``activation.pattern``) or the set of probes to entries.  Each
entry owns the case keys only it (or a few entries) use, with their units,
defaults and allowed values; the case schema (``ibfsi schema``) is generated from
the registries, so a new entry's keys are validated and documented with no other
edit.  Adding a body shape, for example, is one module that calls
``BODY_SHAPES.register(BodyShape(...))`` (see :mod:`ibfsi.bodies.registry`).
"""

from __future__ import annotations

from typing import Generic, Iterator, TypeVar

from .keys import Key

E = TypeVar("E")


class Registry(Generic[E]):
    def __init__(self, section: str, what: str):
        self.section = section     # the case section whose keys the entries own
        self.what = what           # e.g. "body.shape", for messages
        self._entries: dict[str, E] = {}
        self.version = 0           # bumped on every change (the live schema's cache key)

    def register(self, entry: E) -> E:
        name = entry.name
        if name in self._entries and self._entries[name] is not entry:
            raise ValueError(f"{self.what}: {name!r} is already registered")
        for k, key in entry.keys.items():   # a key shared by several entries must mean one thing
            for other in self._entries.values():
                o = other.keys.get(k)
                if o is not None and (o.kind, o.unit, o.default) != (key.kind, key.unit, key.default):
                    raise ValueError(f"{self.what} {name!r}: key {self.section}.{k} is declared "
                                     f"differently by {other.name!r}")
        self._entries[name] = entry
        self.version += 1
        return entry

    def unregister(self, name: str) -> None:
        if self._entries.pop(name, None) is not None:
            self.version += 1

    def __getitem__(self, name: str) -> E:
        try:
            return self._entries[name]
        except KeyError:
            raise KeyError(f"{self.what}: {name!r} is not one of {', '.join(self._entries)}") from None

    def __contains__(self, name) -> bool:
        return name in self._entries

    def __iter__(self) -> Iterator[E]:
        return iter(self._entries.values())

    def names(self) -> tuple[str, ...]:
        return tuple(self._entries)

    def owned_keys(self) -> dict[str, Key]:
        """The section keys the entries own, in registration order; a key shared by several
        entries appears once, its text joined from theirs."""
        out: dict[str, Key] = {}
        users: dict[str, list[str]] = {}
        for e in self._entries.values():
            for k, key in e.keys.items():
                users.setdefault(k, []).append(e.name)
                if k not in out:
                    out[k] = key
                elif key.doc and key.doc not in out[k].doc:
                    from dataclasses import replace

                    out[k] = replace(out[k], doc=f"{out[k].doc}; {key.doc}")
        return out

    def owners(self, key: str) -> list[str]:
        return [e.name for e in self._entries.values() if key in e.keys]
