"""Errors that end a command with one line and a non-zero exit (cli.main), no traceback."""


class QualityError(Exception):
    """A run failed a quality gate under the strict switch (its file is written, marked)."""


class OutputError(Exception):
    """An output cannot or must not be written: exists, is an input, not writable, no room,
    being written by another process."""


class InputError(ValueError):
    """An input file cannot be read as what the command expects."""
