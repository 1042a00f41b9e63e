"""tcsim's imports run one way: no module reaches itself again through its imports.

Every ``import tcsim...`` and ``from tcsim... import`` is read from the source (module level
and inside functions alike: a function-level import closes a circle as surely, only later), so
the test sees the code as written, without importing it."""

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "tcsim"


def module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def imports(path: Path, modules: set) -> set:
    """The tcsim modules that the file imports (a name imported from a package is its
    submodule when there is one, else the package)."""
    here = module_name(path)
    package = here if path.name == "__init__.py" else here.rpartition(".")[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), str(path))):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:  # relative: from . import x, from ..y import z
                anchor = package.split(".")[:len(package.split(".")) - node.level + 1]
                base = ".".join(anchor + ([base] if base else []))
            for alias in node.names:
                sub = f"{base}.{alias.name}"
                found.add(sub if sub in modules else base)
    return {m for m in found if m in modules and m != here}


def graph() -> dict:
    files = sorted(PACKAGE.rglob("*.py"))
    modules = {module_name(f) for f in files}
    return {module_name(f): imports(f, modules) for f in files}


def circles(edges: dict) -> list:
    """The strongly connected parts of more than one module (Tarjan), each sorted."""
    index, low, stack, on, out = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in edges[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            part = []
            while True:
                w = stack.pop()
                on.discard(w)
                part.append(w)
                if w == v:
                    break
            if len(part) > 1:
                out.append(sorted(part))

    for v in sorted(edges):
        if v not in index:
            visit(v)
    return out


def test_the_walk_sees_a_circle():
    # a graph with a circle and a tail: the walk must find the one and not the other
    assert circles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    assert circles({"a": {"b"}, "b": set()}) == []


def test_the_walk_reads_tcsim():
    edges = graph()
    # known arrows of each kind: module level, function level, and a name from a package
    assert "tcsim.geometry" in edges["tcsim.study.study"]
    assert "tcsim.simulate" in edges["tcsim.study.evaluator"]  # inside a function
    assert "tcsim.study.cluster" in edges["tcsim.study.runner"]  # from tcsim.study import cluster
    assert sum(map(len, edges.values())) > 100


def test_no_import_circle():
    found = circles(graph())
    if found:
        pytest.fail("import circles in tcsim (each module reaches itself again): "
                    + "; ".join(" <-> ".join(part) for part in found))
