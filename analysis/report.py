"""`mrgear report`: results/REPORT.md from the sections the commands wrote.

Every result directory mrgear writes holds ``mrgear.json`` (its command, model and
files).  The report is assembled from those markers, not from a fixed list: one
section per directory, in the pipeline's order, headed by the section's own title
(each command titles its Markdown by what it did on which model).  A directory
without the marker is not mrgear's and is left out.  The paper's introduction (its
title and the errata applied: ``analysis/paper/report_intro.md``) heads the report
only when the paper's study model was run; the sections of its reproduction that are
missing are then named.
"""

from __future__ import annotations

import json
import os
import re
import tempfile
from dataclasses import dataclass
from datetime import datetime, timezone
from pathlib import Path

from mrgear.sim.atomic import MARKER
from mrgear.sim.errors import MrgearError

from .output import markdown_code

#: The order of sections: the pipeline's (a command not listed comes after, by directory name).
COMMAND_ORDER = ("modal", "hysteresis", "simulate", "compare", "tune", "freq", "sweep", "droptest", "validate",
                 "touchdown", "fmu", "bench")


def paper_sections() -> tuple[str, ...]:
    """The sections of the paper's reproduction (its recipe, analysis/paper/recipe.toml): a missing one is named
    as not run."""
    from .paper_data import paper_sections as of_recipe

    return of_recipe()


def paper_intro() -> str | None:
    """The introduction of the paper's reproduction (``analysis/paper/report_intro.md``), None without it."""
    from .paper_data import PAPER_DIR

    path = PAPER_DIR / "report_intro.md"
    return path.read_text(encoding="utf-8") if path.is_file() else None


@dataclass(frozen=True)
class Section:
    """One result directory mrgear wrote: its command, model and Markdown file."""

    directory: Path
    command: str
    model: str
    markdown: Path | None

    @property
    def order(self) -> tuple[int, str]:
        rank = COMMAND_ORDER.index(self.command) if self.command in COMMAND_ORDER else len(COMMAND_ORDER)
        return rank, self.directory.name


def sections(results: Path) -> list[Section]:
    """Every subdirectory of ``results`` that holds mrgear's marker, in the pipeline's order."""
    found = []
    for marker in sorted(results.glob(f"*/{MARKER}")):
        try:
            meta = json.loads(marker.read_text(encoding="utf-8"))
        except (UnicodeDecodeError, json.JSONDecodeError):
            continue  # not a marker mrgear wrote: not a section
        command, model = str(meta.get("command", "")), str(meta.get("model", ""))
        found.append(Section(marker.parent, command, model, _markdown_of(marker.parent, command, meta)))
    return sorted(found, key=lambda s: s.order)


def _markdown_of(directory: Path, command: str, meta: dict) -> Path | None:
    """The section's Markdown file: ``<command>.md``, else ``summary.md``, else the first listed."""
    files = [f for f in meta.get("files", []) if isinstance(f, str) and f.endswith(".md")]
    for name in (f"{command}.md", "summary.md", *sorted(files)):
        if (directory / name).is_file():
            return directory / name
    return None


def _is_paper_model(name: str) -> bool:
    """Whether the model of that name is the paper's study, structure included (analysis.paper_data)."""
    from types import SimpleNamespace

    from mrgear.sim.model import load_generated

    from .paper_data import study_for

    try:
        mod = load_generated(name)
    except Exception:  # a model that no longer loads: not the paper's, the section still shows
        return False
    return study_for(SimpleNamespace(name=name, coordinates=mod.COORDINATES, forces=mod.FORCES,
                                     inputs=mod.INPUTS)) is not None


def _intro(found: list[Section]) -> tuple[str, bool]:
    intro = paper_intro()
    if intro is not None and any(_is_paper_model(s.model) for s in found if s.command in paper_sections()):
        return intro, True
    models = sorted({s.model for s in found if s.model})
    listed = ", ".join(markdown_code(m) for m in models) or "none yet"
    return (f"# mrgear results\n\nModels: {listed}.  Each section below was written by one `mrgear` command; its "
            "directory holds the figures and a CSV beside each.\n"), False


def _section(results: Path, section: Section) -> str:
    path = section.markdown
    sub = section.directory.relative_to(results).as_posix()
    if path is None:
        return f"## `mrgear {section.command}` ({sub}/)\n\n*No Markdown summary in `{sub}/`.*\n"
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError as err:
        raise MrgearError(f"{path}: not UTF-8 text (byte {err.start}), so not a section mrgear wrote; run "
                          f"`mrgear {section.command}` again, or remove it") from None
    text = re.sub(r"^(#+) ", lambda m: "#" + m.group(1) + " ", text, flags=re.M)  # one level down
    if not text.startswith("## "):
        text = f"## `mrgear {section.command}` ({sub}/)\n\n" + text
    # image and file links relative to results/
    return re.sub(r"\]\((?!https?:|/)([^)]+)\)", lambda m: f"]({sub}/{m.group(1)})", text)


def _not_run(found: list[Section]) -> list[str]:
    done = {s.command for s in found}
    return [f"## `mrgear {c}`\n\n*Not run: `mrgear {c}` writes `{c}/`.*\n" for c in paper_sections() if c not in done]


def write(results: str | Path) -> Path:
    """Write ``results/REPORT.md`` (replaced as a whole, never half-written); return its path.

    Raises
    ------
    MrgearError
        If ``results`` is not a directory, ``REPORT.md`` is not a file, or a section is not UTF-8 text.
    """
    results = Path(results)
    out = results / "REPORT.md"
    if results.exists() and not results.is_dir():
        raise MrgearError(f"{results}: not a directory; --out is the results directory the report is written into")
    if out.exists() and (out.is_symlink() or not out.is_file()):
        raise MrgearError(f"{out}: exists and is not a file; refusing to replace it (move it away)")
    stamp = datetime.now(timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    found = sections(results) if results.is_dir() else []
    intro, paper = _intro(found)
    parts = [intro, f"Generated {stamp}.\n"] + [_section(results, s) for s in found] + (_not_run(found) if paper else [])
    results.mkdir(parents=True, exist_ok=True)
    fh = tempfile.NamedTemporaryFile("w", dir=results, delete=False, prefix=".REPORT.md.", suffix=".tmp",
                                     encoding="utf-8")
    try:
        with fh:
            fh.write("\n".join(parts))
        mask = os.umask(0o022)
        os.umask(mask)
        os.chmod(fh.name, 0o666 & ~mask)  # mkstemp makes 0600; the report follows the umask like any file
        Path(fh.name).replace(out)
    except BaseException:
        Path(fh.name).unlink(missing_ok=True)  # a full disk, Ctrl-C: no half report, no temporary left
        raise
    return out
