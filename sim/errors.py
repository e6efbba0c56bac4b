"""Errors a user can act on.  The CLI prints these as one line, never a traceback."""


class MrgearError(Exception):
    """Base class of every error meant for the user."""
