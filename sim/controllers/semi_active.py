"""Classic semi-active laws beyond the paper (placeholder registry, filled below)."""

from __future__ import annotations


def by_name(name: str):
    """The semi-active law called ``name`` with default gains, or None."""
    return None
