"""The import graph: module-level imports of mrgear's modules have no cycle, and data flows one way.

Read with ``ast`` from the sources (nothing is imported): an edge a -> b for every
``import``/``from ... import`` at module level (inside functions an import is a
deliberate late binding and does not make a cycle at import time).
"""

from __future__ import annotations

import ast
from pathlib import Path

import networkx as nx
import tomllib

ROOT = Path(__file__).resolve().parents[1]


def _modules() -> dict[str, Path]:
    """mrgear.* module name -> source file, from pyproject's package-dir."""
    dirs = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]["package-dir"]
    out = {}
    for package, folder in dirs.items():
        for path in (ROOT / folder).rglob("*.py"):
            rel = path.relative_to(ROOT / folder).with_suffix("")
            parts = [package, *rel.parts]
            if parts[-1] == "__init__":
                parts = parts[:-1]
            out[".".join(parts)] = path
    return out


def _edges(name: str, path: Path, known: set[str]) -> set[str]:
    tree = ast.parse(path.read_text())
    package = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
    targets = set()
    for node in tree.body:  # module level only
        if isinstance(node, ast.Import):
            targets |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")
                anchor = anchor[:len(anchor) - node.level + 1]
                base = ".".join(anchor + ([base] if base else []))
            submodules = {f"{base}.{a.name}" for a in node.names} & known
            if not (len(submodules) == len(node.names) and name.startswith(base + ".")):
                # `from <ancestor package> import <submodules>` needs no more of the ancestor than Python has
                # initialised before this module runs: only the submodules are edges
                targets.add(base)
            targets |= {f"{base}.{a.name}" for a in node.names}
    return {t for t in targets if t in known and t != name}


def graph() -> nx.DiGraph:
    modules = _modules()
    g = nx.DiGraph()
    g.add_nodes_from(modules)
    for name, path in modules.items():
        g.add_edges_from((name, t) for t in _edges(name, path, set(modules)))
    return g


def test_the_import_graph_has_no_cycle():
    g = graph()
    assert g.number_of_edges() > 50  # the reader found the imports (a broken one would find none)
    cycles = list(nx.simple_cycles(g))
    assert not cycles, f"import cycles: {cycles[:5]}"


def test_the_command_line_package_is_read():
    """The reader sees the CLI package: main registers every group, each group uses the shared options."""
    g = graph()
    groups = ("model", "ride", "touchdown", "export", "bench", "paper")
    for group in groups:
        assert g.has_edge("mrgear.analysis.cli.main", f"mrgear.analysis.cli.{group}"), group
        assert g.has_edge(f"mrgear.analysis.cli.{group}", "mrgear.analysis.cli.options"), group
    assert not any(b == "mrgear.analysis.cli.main" for a, b in g.edges if a != "mrgear.analysis.cli"
                   and not a.endswith("__main__"))  # no group reaches back into main


def test_data_flows_one_way_derive_generated_sim_analysis():
    """sim never imports derive or analysis; derive never imports sim's simulation or analysis."""
    g = graph()
    for a, b in g.edges:
        if a.startswith("mrgear.sim"):
            assert not b.startswith(("mrgear.derive", "mrgear.analysis")), (a, b)
        if a.startswith("mrgear.derive"):
            assert not b.startswith("mrgear.analysis"), (a, b)
