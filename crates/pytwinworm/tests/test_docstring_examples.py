"""Every public function and class of the package shows a ``>>>`` example, and every example
of the package runs with its output checked.

The public names are those of ``pytwinworm.__all__`` and, recursively, of each module listed
there (``fuzzy``, ``plot``, ``vocabulary``). A public method of a public class is shown either
by an example in its own docstring or by one in its class's docstring that calls it.

The examples are read from the installed package the way ``help()`` and the rendered
reference (``scripts/pydoc``) read them: the runtime ``__doc__``, which for the native
classes and functions is the Rust doc comment (pyo3 exposes it). They run through
:mod:`doctest` rather than ``pytest --doctest-modules``, which collects only Python source
files: the native module has none, so the examples of its functions (``parameter_limits``)
would never run. Here the finder is given every module of the package, the native one
included, and the public objects themselves, so nothing escapes it; each docstring is one
test named after its object. The stub ``_pytwinworm.pyi`` repeats no
docstring of the native module (a second copy would drift, and pdoc would show it instead).
"""

from __future__ import annotations

import ast
import doctest
import importlib
import inspect
import pathlib
import pkgutil
import types
from typing import Any, Dict, Iterator, List, Tuple

import numpy as np
import pytest

import pytwinworm as tw

NATIVE = tw._pytwinworm
#: The names every example may use without importing them (numpy's and scipy's convention,
#: with the package's own short name), besides those of the module that lists its object.
CONVENTION = {"np": np, "tw": tw}
STUB = pathlib.Path(tw.__file__).parent / "_pytwinworm.pyi"


def public_modules() -> List[types.ModuleType]:
    """The package and, recursively, every module its ``__all__`` lists."""
    out: List[types.ModuleType] = []
    todo = [tw]
    while todo:
        module = todo.pop(0)
        if module in out:
            continue
        out.append(module)
        for name in getattr(module, "__all__", []):
            value = getattr(module, name)
            if isinstance(value, types.ModuleType):
                todo.append(value)
    return out


def is_method(value: Any) -> bool:
    return inspect.isroutine(value) or isinstance(value, (staticmethod, classmethod))


def public_objects() -> Iterator[Tuple[types.ModuleType, str, Any]]:
    """``(module listing it, qualified name, object)`` for every public function and class, and every public
    method (properties and attributes left out) of each public class."""
    for module in public_modules():
        for name in module.__all__:
            value = getattr(module, name)
            if not (inspect.isclass(value) or inspect.isroutine(value)):
                continue
            qualified = f"{module.__name__}.{name}"
            yield module, qualified, value
            if inspect.isclass(value):
                for attr, member in vars(value).items():
                    if not attr.startswith("_") and is_method(member):
                        yield module, f"{qualified}.{attr}", getattr(value, attr)


def examples(obj: Any) -> str:
    """The source of the examples of ``obj``'s runtime docstring that run (those marked
    ``+SKIP`` left out), one string."""
    parsed = doctest.DocTestParser().get_examples(inspect.getdoc(obj) or "")
    return "".join(e.source for e in parsed if not e.options.get(doctest.SKIP))


#: The methods that need a board to run: the class's example shows them (not run), and the
#: board tests (test_board.py) run them on the QEMU board of scripts/board-sim.
NEEDS_A_BOARD = {f"pytwinworm.Board.{m}" for m in (
    "clear_fault", "close", "configure", "move", "reconnect", "save", "select_plant", "status")}


def test_every_public_function_and_class_shows_an_example() -> None:
    missing = []
    for module, qualified, obj in public_objects():
        if examples(obj) or qualified in NEEDS_A_BOARD:
            continue
        # A method: its class's examples may show it instead of its own.
        owner, _, attr = qualified[len(module.__name__) + 1:].rpartition(".")
        cls = getattr(module, owner, None) if owner else None
        if inspect.isclass(cls) and f".{attr}(" in examples(cls):
            continue
        missing.append(qualified)
    assert not missing, f"no >>> example for: {', '.join(missing)}"


def package_modules() -> List[types.ModuleType]:
    """Every module of the installed package (the command-line entry point left out: importing
    it runs nothing, but it is not an API), the native module included."""
    names = [info.name for info in pkgutil.walk_packages(tw.__path__, "pytwinworm.")
             if info.name != "pytwinworm.__main__"]
    return [tw] + [importlib.import_module(name) for name in sorted(names)]


def collect() -> Dict[str, doctest.DocTest]:
    """Every docstring of the package that holds examples, by the name of its object; a
    docstring reachable under several names (re-exports) counted once."""
    finder = doctest.DocTestFinder(exclude_empty=True)
    tests: Dict[str, doctest.DocTest] = {}
    seen = set()

    def add(found: List[doctest.DocTest]) -> None:
        for test in found:
            if test.examples and test.docstring not in seen:
                seen.add(test.docstring)
                tests[test.name] = test

    for module in package_modules():
        add(finder.find(module))
    # The names of an example are those of the module that lists its object, as doctest
    # gives a module's own docstrings.
    for module, qualified, obj in public_objects():
        add(finder.find(obj, qualified, module=False, globs=vars(module)))
    return tests


TESTS = collect()


def test_every_example_of_a_public_object_is_run() -> None:
    # The native objects' examples among them: their docstrings are the Rust doc comments.
    run = {test.docstring for test in TESTS.values()}
    assert [q for _, q, obj in public_objects() if examples(obj) and obj.__doc__ not in run] == []
    assert "pytwinworm.Plant" in TESTS and "pytwinworm.fuzzy.Mamdani" in TESTS, sorted(TESTS)


@pytest.mark.parametrize("name", sorted(TESTS))
def test_example(name: str, tmp_path: pathlib.Path, monkeypatch: pytest.MonkeyPatch) -> None:
    # Examples that write files write them in a fresh directory.
    monkeypatch.chdir(tmp_path)
    test = TESTS[name]
    test.globs.update(CONVENTION)
    # No option flags: an example that needs one says so itself (``# doctest: +ELLIPSIS``),
    # so it also passes as plain doctest or pytest run it.
    runner = doctest.DocTestRunner()
    report: List[str] = []
    runner.run(test, out=report.append, clear_globs=True)
    result = runner.summarize(verbose=False)
    assert result.failed == 0, "".join(report)
    # Figures drawn by an example are closed, so none piles up across the run.
    plt = __import__("sys").modules.get("matplotlib.pyplot")
    if plt is not None:
        plt.close("all")


def stub_docstrings() -> List[str]:
    """The classes and functions of the stub that carry a docstring."""
    out: List[str] = []

    def walk(body: List[ast.stmt], prefix: str) -> None:
        for node in body:
            if isinstance(node, (ast.ClassDef, ast.FunctionDef)):
                if ast.get_docstring(node) is not None:
                    out.append(prefix + node.name)
                if isinstance(node, ast.ClassDef):
                    walk(node.body, f"{prefix}{node.name}.")

    walk(ast.parse(STUB.read_text(encoding="utf-8")).body, "")
    return out


def test_the_stub_repeats_no_docstring_of_the_native_module() -> None:
    assert stub_docstrings() == []


def test_every_public_object_has_a_docstring_at_run_time() -> None:
    # For the native objects that is the Rust doc comment, the one source.
    assert [q for _, q, obj in public_objects() if not inspect.getdoc(obj)] == []
