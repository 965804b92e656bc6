"""Imports only go down: every ``import snapfit...`` in src/ (module level or inside a
function alike: a late import hides a dependency, it does not remove it) must point at the
same layer or a lower one of ``docs/ARCHITECTURE.md``, and no set of modules imports
itself round in a cycle."""

from __future__ import annotations

import ast
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SRC = ROOT / "src"
DOC = ROOT / "docs" / "ARCHITECTURE.md"


def layers() -> dict[str, int]:
    """``snapfit.<top> -> layer`` from the doc's layer table (rows ``| n | `a`, `b` | ...``)."""
    out: dict[str, int] = {}
    for m in re.finditer(r"^\| (\d+) \| ([^|]+) \|", DOC.read_text(), re.M):
        for name in re.findall(r"`([\w.]+)`", m.group(2)):
            out[name] = int(m.group(1))
    return out


def module_name(path: Path) -> str:
    parts = list(path.relative_to(SRC).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def imports(path: Path, name: str) -> set[str]:
    """The snapfit modules a file imports (``from a import b`` counts a.b when it is one)."""
    tree = ast.parse(path.read_text(), str(path))
    pkg = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                up = pkg.split(".")[: len(pkg.split(".")) - node.level + 1]
                base = ".".join([*up, base] if base else up)
            found.add(base)
            found.update(f"{base}.{a.name}" for a in node.names)
    return {m for m in found if m == "snapfit" or m.startswith("snapfit.")}


def graph() -> dict[str, set[str]]:
    files = {module_name(p): p for p in SRC.rglob("*.py")}
    return {
        name: {m for m in imports(path, name) if m in files and m != name}
        for name, path in files.items()
    }


def layer_of(module: str, table: dict[str, int]) -> tuple[str, int]:
    """The most specific entry of the table naming the module or a package above it."""
    if module == "snapfit":
        return module, table[module]
    parts = module.split(".")
    for i in range(len(parts), 1, -1):  # `snapfit` itself covers only snapfit/__init__
        key = ".".join(parts[:i])
        if key in table:
            return key, table[key]
    raise AssertionError(f"{module} is in no layer of docs/ARCHITECTURE.md: add it there")


def test_every_module_has_a_layer() -> None:
    table = layers()
    assert table, "docs/ARCHITECTURE.md has no layer table"
    for name in graph():
        layer_of(name, table)


def test_imports_only_go_down() -> None:
    table = layers()
    bad = []
    for name, deps in sorted(graph().items()):
        _, mine = layer_of(name, table)
        for dep in sorted(deps):
            key, theirs = layer_of(dep, table)
            # `import snapfit.x.y` also runs snapfit/__init__: the root package is layer 0
            if theirs > mine:
                bad.append(f"{name} (layer {mine}) imports {dep} (`{key}`, layer {theirs})")
    assert not bad, "imports against docs/ARCHITECTURE.md:\n" + "\n".join(bad)


def test_no_import_cycles() -> None:
    g = graph()
    # a package's __init__ re-exporting its own modules is not a cycle of dependencies:
    # drop edges from a package to its own submodules
    for name, deps in g.items():
        if (SRC / name.replace(".", "/") / "__init__.py").is_file():
            g[name] = {d for d in deps if not d.startswith(name + ".")}
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    cycles: list[list[str]] = []

    def visit(v: str) -> None:  # Tarjan's strongly connected components
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in sorted(g[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                cycles.append(sorted(comp))

    for v in sorted(g):
        if v not in index:
            visit(v)
    assert not cycles, "import cycles:\n" + "\n".join(" <-> ".join(c) for c in cycles)


MAX_LINES = 500


def test_no_module_over_500_lines_without_a_reason() -> None:
    """A longer module says why in its first line: ``# long: <reason>``."""
    bad = []
    for p in sorted(SRC.rglob("*.py")):
        lines = p.read_text().splitlines()
        if len(lines) > MAX_LINES and not (lines and lines[0].startswith("# long: ")):
            bad.append(f"{p.relative_to(SRC)}: {len(lines)} lines")
    assert not bad, "split these modules or give a `# long: ` reason at their top:\n" + "\n".join(
        bad
    )
