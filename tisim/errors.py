"""The errors a user can cause, told apart from internal ones.

* :class:`InputError`: refused input (a case file, a results file, a checkpoint, a folder or a
  command-line value that is not what it must be).  The CLI prints its message as one line on
  stderr and exits with status 2, without a traceback; nothing in the output folder changes.
* :class:`InputFileError`: an :class:`InputError` about one file (named in the message).

Anything else escaping the CLI is an internal error: it keeps its traceback and asks for a bug
report.
"""
from __future__ import annotations


class InputError(ValueError):
    """Refused input; the message names the key, file or value and says what is allowed."""


class InputFileError(InputError):
    """A file that is missing, unreadable, truncated, corrupted or of the wrong kind."""

    def __init__(self, path, problem: str):
        self.path = str(path)
        self.problem = problem
        super().__init__(f"{path}: {problem}")


class RunInterrupted(Exception):
    """Raised inside a model's phase when the run was asked to stop (SIGINT / SIGTERM); the
    message says where.  The simulation catches it, keeps the last checkpoint and marks the
    result ``interrupted``."""
