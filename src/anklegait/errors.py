"""The package's user-facing error base class.

Every error that a bad input can cause (a file, a field, a parameter, a byte offset) derives
from :class:`AnkleGaitError`; its message starts with the file, field or parameter at fault,
so the command line can print it as one line ``error: <message>`` without a traceback.
"""

from __future__ import annotations


class AnkleGaitError(Exception):
    """A bad input, reported to the user; the message names the file, field or parameter."""


class ParameterError(AnkleGaitError, ValueError):
    """A parameter, option or array outside what the function accepts (its message names
    it). A ``ValueError`` too, so callers that catch that keep working; the command line
    prints it as one ``error:`` line."""
