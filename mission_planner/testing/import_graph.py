"""The import graph between the package's parts, and the order data flows through them.

``LAYERS`` is ``../shared/design.md``'s flow, lowest first: a part may import from a lower
layer (or its own), never from a higher one. Imports are read from the source (module level
and the lazy ones inside functions alike), so a lazy import against the flow counts too.
"""

from __future__ import annotations

import ast
from collections import defaultdict
from pathlib import Path

__all__ = ["LAYERS", "edges_against_the_flow", "part_edges"]

#: The package's parts (subpackages and top-level modules), in the order the data flows.
LAYERS: tuple[frozenset[str], ...] = tuple(
    frozenset(layer)
    for layer in (
        {"errors"},
        {"defaults", "fileio", "dask_cluster", "gc_tuning"},
        {"geo", "sensor"},
        {"coverage"},
        {"boat"},
        {"mission"},
        {"request", "summary"},
        {"layout"},
        {"planner"},
        {"campaign"},
        {"geofence"},
        {"missions"},
        {"output"},
        {"link"},
        {"flown"},
        {"sim"},
        {"blind"},
        {"cli_link", "cli_simulate", "cli_resume", "cli_sensor", "cli_batch", "cli_progress"},
        {"cli"},
        {"testing"},
        {"__init__"},  # the package's lazy front door re-exports from anywhere
    )
)

_PACKAGE = Path(__file__).resolve().parents[1]


def _part(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else "__init__"


def part_edges(package: Path = _PACKAGE) -> dict[str, set[str]]:
    """Which parts each part imports from (every import of ``mission_planner.*`` in it)."""
    edges: dict[str, set[str]] = defaultdict(set)
    for path in sorted(package.rglob("*.py")):
        rel = path.relative_to(package.parent).with_suffix("").as_posix().replace("/", ".")
        source = _part(rel.removesuffix(".__init__"))
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                names = [node.module]
            elif isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            else:
                continue
            for name in names:
                if name.startswith("mission_planner.") and _part(name) != source:
                    edges[source].add(_part(name))
    return dict(edges)


def edges_against_the_flow(edges: dict[str, set[str]]) -> list[tuple[str, str]]:
    """(importer, imported) pairs where the imported part is not below the importer, or
    where either is in no layer (a new part must be placed in ``LAYERS``)."""
    rank = {part: i for i, layer in enumerate(LAYERS) for part in layer}
    wrong = []
    for source, targets in sorted(edges.items()):
        for target in sorted(targets):
            if source not in rank or target not in rank or rank[target] >= rank[source]:
                wrong.append((source, target))
    return wrong
