"""Shared figure set-up: line styles per voltage law, and saving.

Importing this sets no backend (a notebook keeps its inline figures); the
``mrgear`` command line chooses ``Agg`` in ``main()`` (``mrgear.configure``).
The named laws' styles are data (``analysis/paper/line_styles.toml``, the paper's).
"""

from __future__ import annotations

import tomllib
from functools import lru_cache
from pathlib import Path

import matplotlib.pyplot as plt

#: Colours of the laws without a style of their own, in turn.
CYCLE = ("tab:green", "tab:orange", "tab:purple", "tab:brown", "tab:olive", "tab:cyan", "tab:pink")
#: The Line2D properties a style file may set.
STYLE_KEYS = {"linestyle", "color", "label", "linewidth", "marker"}


@lru_cache(maxsize=4)
def _styles_in(path: Path) -> dict[str, dict]:
    if not path.is_file():
        return {}
    raw = tomllib.loads(path.read_text(encoding="utf-8"))
    return {name: {k: v for k, v in style.items() if k in STYLE_KEYS} for name, style in raw.items()
            if isinstance(style, dict)}


def controller_styles() -> dict[str, dict]:
    """Law name -> its line style (``analysis/paper/line_styles.toml``; empty when that file is absent)."""
    from .paper_data import PAPER_DIR

    return _styles_in(PAPER_DIR / "line_styles.toml")


def style_for(name: str, index: int = 0) -> dict:
    """The line style of law ``name``: its own where the style file names it, else a distinct colour.

    Parameters
    ----------
    name : str
        The law's name (``"passive"``, ``"pid"``, ...).
    index : int
        The law's position among those drawn (picks the colour of an unnamed law).

    Returns
    -------
    dict
        Keyword arguments of ``Axes.plot`` (linestyle, color, label).

    Examples
    --------
    >>> style_for("my_law", 0)["linestyle"]
    '-.'
    """
    styles = controller_styles()
    if name in styles:
        return dict(styles[name])
    return dict(linestyle="-.", color=CYCLE[index % len(CYCLE)], label=name[:1].upper() + name[1:])


def save(fig, path) -> None:
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


__all__ = ["plt", "save", "style_for", "controller_styles"]
