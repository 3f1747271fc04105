"""The root of every error a user can cause; the CLI prints these without a traceback."""

from __future__ import annotations


class AtepomdpError(Exception):
    """A failure caused by input or environment, reported to the user as one message."""


class LocatedError(AtepomdpError):
    """An error at a place in a file: ``FILE:LINE:COL: message`` (line and column 1-based)."""

    def __init__(
        self,
        message: str,
        file: str | None = None,
        line: int | None = None,
        column: int | None = None,
    ) -> None:
        self.message = message
        self.file = file
        self.line = line
        self.column = column
        super().__init__(str(self))

    def __str__(self) -> str:
        where = [str(p) for p in (self.file, self.line, self.column) if p is not None]
        return f"{':'.join(where)}: {self.message}" if where else self.message
