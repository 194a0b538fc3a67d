"""The one exception ``boom-bag`` raises for bad input; the CLI prints it on one line, exit 2."""

from __future__ import annotations

from pathlib import Path


class BagError(Exception):
    """A bag (or an output path) cannot be used; the message names the file and the problem."""

    def __init__(self, path: str | Path, problem: str) -> None:
        super().__init__(f"{path}: {problem}")
        self.path = Path(path)
        self.problem = problem
