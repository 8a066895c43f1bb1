"""``Key``: one case-file entry's type, default, unit and allowed values.

Kept free of imports so that every module that owns keys (the registries of body
shapes, initial fields, activation patterns and probes) can declare them.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True)
class Key:
    kind: str                      # "float", "int", "bool", "str", "floats", "ints", "tables"
    default: Any = None            # None: optional with no default; REQUIRED: must be given
    doc: str = ""
    unit: str = ""
    choices: tuple = ()
    min: float | None = None       # inclusive lower bound
    gt: float | None = None        # exclusive lower bound
    max: float | None = None       # inclusive upper bound
    length: tuple[int, ...] = ()   # allowed list lengths
    fields: tuple = ()             # "tables": ((name, Key), ...), each table's own keys (TOML
    #                                arrays of tables, [[section.key]]); tables may nest


class _Required:
    def __repr__(self):
        return "REQUIRED"


REQUIRED = _Required()
