"""The package's modules are layered: no import circle, and no module imports one above it.

Every ``import`` statement of every module is read from its source, those inside functions
and under ``if TYPE_CHECKING:`` included (a late import still makes a circle, even where it
happens to run), and the graph of the package's own modules must be acyclic and follow
:data:`LAYERS`.
"""

from __future__ import annotations

import ast
import pathlib
from typing import Dict, List, Optional, Set

import pytwinworm as tw

PACKAGE = pathlib.Path(tw.__file__).parent
#: The package's compiled module: a submodule, but not one of the graph's.
NATIVE = "_pytwinworm"

#: The layers, bottom first: a module imports only modules of its own layer or below.
LAYERS = [
    {"_optional", "_figures", "vocabulary"},
    {"fuzzy", "sim", "experiment", "sensitivity", "identify", "telemetry", "board", "_testing"},
    {"design_sweep"},
    {"plot"},
    {"report"},
    {"__init__"},
    {"__main__"},
]


def modules() -> Dict[str, pathlib.Path]:
    return {p.stem: p for p in sorted(PACKAGE.glob("*.py"))}


def imports_of(source: str, known: Set[str]) -> Set[str]:
    """The package modules the module ``source`` imports anywhere (the native module and
    other packages left out); ``__init__`` for a name taken from the package itself."""
    out: Set[str] = set()

    def target(dotted: Optional[str], names: List[str]) -> None:
        if dotted:
            out.add(dotted.split(".")[0])
        else:
            out.update(name if name in known | {NATIVE} else "__init__" for name in names)

    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.ImportFrom):
            names = [a.name for a in node.names]
            if node.level == 1:
                target(node.module, names)
            elif node.level == 0 and (node.module or "").split(".")[0] == "pytwinworm":
                target(node.module.partition(".")[2] or None, names)
        elif isinstance(node, ast.Import):
            for alias in node.names:
                head, _, rest = alias.name.partition(".")
                if head == "pytwinworm":
                    target(rest or "__init__", [])
    return out & known


def graph() -> Dict[str, Set[str]]:
    found = modules()
    known = set(found)
    return {name: imports_of(path.read_text(encoding="utf-8"), known)
            for name, path in found.items()}


def cycle(edges: Dict[str, Set[str]]) -> Optional[List[str]]:
    """A circle of imports as the list of its modules, or None."""
    state: Dict[str, int] = {}
    stack: List[str] = []

    def visit(m: str) -> Optional[List[str]]:
        state[m] = 1
        stack.append(m)
        for n in sorted(edges.get(m, ())):
            if state.get(n) == 1:
                return stack[stack.index(n):] + [n]
            if n not in state:
                found = visit(n)
                if found:
                    return found
        stack.pop()
        state[m] = 2
        return None

    for m in sorted(edges):
        if m not in state:
            found = visit(m)
            if found:
                return found
    return None


def test_the_reader_sees_late_and_type_only_imports():
    known = {"plot", "sim", "experiment", "report", "__init__"}
    source = ("def f():\n    from .plot import response\n"
              "if TYPE_CHECKING:\n    from .experiment import Table\n"
              "from . import sim, __version__\nimport pytwinworm.report\nimport numpy\n"
              "from ._pytwinworm import Plant\n")
    assert imports_of(source, known) == {"plot", "experiment", "sim", "report", "__init__"}


def test_a_circle_is_found():
    assert cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert cycle({"a": {"b"}, "b": set(), "c": {"a"}}) is None


def test_no_module_of_the_package_imports_another_in_a_circle():
    edges = graph()
    assert {"plot", "sim", "experiment", "design_sweep", "vocabulary"} <= set(edges)
    assert cycle(edges) is None, " -> ".join(cycle(edges) or [])


def test_each_module_imports_only_its_layer_or_below():
    edges = graph()
    rank = {m: k for k, layer in enumerate(LAYERS) for m in layer}
    assert set(edges) == set(rank), "a module missing from LAYERS"
    upward = [(m, n) for m, ns in edges.items() for n in ns if rank[n] > rank[m]]
    assert upward == []
    # The data classes reach the figures only through the registry, never by an import.
    for data in LAYERS[1]:
        assert "plot" not in edges[data] and "design_sweep" not in edges[data], data
    assert edges["vocabulary"] == set() and edges["_figures"] == set()
