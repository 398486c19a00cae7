"""The one error type for bad input: it always names the file and the problem."""

from __future__ import annotations


class InputError(ValueError):
    """A source file that cannot be turned into a human motion.

    ``str(err)`` reads ``"<path>: <problem>"``; stages record ``path`` and ``problem`` separately
    in their rejection tables and go on with the other files.
    """

    def __init__(self, path: str, problem: str) -> None:
        super().__init__(f"{path}: {problem}")
        self.path = str(path)
        self.problem = problem
