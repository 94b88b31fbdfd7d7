"""The one path by which bad input reaches the user: ``annulus: error: <one line>``, exit 2.

A command turns the ``ValueError`` (or ``OSError``) of a check it calls into a
:class:`UsageError` with :func:`user_input`; :func:`annulus.cli.main` prints it with
:func:`report`.  Nothing else prints an error line.
"""

from __future__ import annotations

import argparse
import contextlib
import sys
from collections.abc import Iterator

#: Exit code of bad input (argparse's own).
USAGE_EXIT = 2


class UsageError(Exception):
    """Bad user input: reported as one line with exit code 2."""


class Parser(argparse.ArgumentParser):
    """An argument parser whose own errors are :class:`UsageError` (one line, exit 2)."""

    def error(self, message: str) -> None:
        raise UsageError(message)


@contextlib.contextmanager
def user_input(*kinds: type[Exception]) -> Iterator[None]:
    """Turn an exception of ``kinds`` (default ``ValueError``) raised inside into a
    :class:`UsageError` carrying its message."""
    caught = kinds or (ValueError,)
    try:
        yield
    except caught as err:
        raise UsageError(one_line(err)) from None


def one_line(err: Exception) -> str:
    """The message of ``err`` on one line; an ``OSError`` as ``<path>: <reason>``."""
    if isinstance(err, OSError) and err.strerror:
        text = err.strerror if err.filename is None else f"{err.filename}: {err.strerror}"
    else:
        text = str(err)
    return " ".join(text.split())


def report(err: UsageError) -> int:
    """Print ``annulus: error: <message>`` on stderr; the exit code of bad input."""
    print(f"annulus: error: {err}", file=sys.stderr)
    return USAGE_EXIT


def warn(warning: str) -> None:
    """Print ``annulus: warning: <warning>`` on stderr."""
    print(f"annulus: warning: {warning}", file=sys.stderr)
