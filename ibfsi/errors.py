"""The errors every layer may raise, on the ground floor (no imports), so that raising one
never imports the case loader."""

from __future__ import annotations


class CaseError(ValueError):
    """A case document is invalid; ``messages`` lists each problem (one line each)."""

    def __init__(self, messages: list[str]):
        self.messages = list(messages)
        super().__init__("\n".join(self.messages))
