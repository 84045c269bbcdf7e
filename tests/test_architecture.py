"""The layer rule, checked on the source: core ← baselines ← experiments ← bench / cli; viz on
core only; no import cycle between modules.

Every import statement counts for the layers, at top level, inside functions and under
``TYPE_CHECKING``; for cycles every import counts except those under ``TYPE_CHECKING`` (made
for annotations only, never executed).
The folders ``baselines/`` and ``viz/`` install as ``singav.baselines`` and ``singav.viz``. The
package facade ``singav/__init__.py`` re-exports the core at import time and serves the solver
registry (``singav.solvers``) lazily from inside a function.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
#: source folder → installed package name
FOLDERS = {"singav": "singav", "baselines": "singav.baselines", "viz": "singav.viz"}
#: layer → the layers it may import from
ALLOWED = {
    "utils": {"utils"},
    "core": {"utils", "core"},
    "baselines": {"utils", "core", "baselines"},
    "viz": {"utils", "core", "viz"},
    "experiments": {"utils", "core", "baselines", "experiments", "facade"},
    "bench": {"utils", "core", "baselines", "experiments", "bench", "facade"},
    "cli": {"utils", "core", "baselines", "experiments", "bench", "cli", "viz", "facade"},
    "facade": {"utils", "core", "baselines"},
}


def layer(module: str) -> str:
    """The layer of an installed module name."""
    if module == "singav":
        return "facade"
    for sub in ("utils", "baselines", "viz", "experiments", "bench", "cli"):
        if module == f"singav.{sub}" or module.startswith(f"singav.{sub}."):
            return sub
    return "core"


def modules(root: Path, folders: dict[str, str]) -> dict[str, tuple[Path, bool]]:
    """Installed module name → (file, is a package ``__init__``)."""
    out = {}
    for folder, package in folders.items():
        for path in sorted((root / folder).rglob("*.py")):
            rel = path.relative_to(root / folder).with_suffix("")
            parts = [p for p in rel.parts if p != "__init__"]
            out[".".join([package, *parts])] = (path, path.name == "__init__.py")
    return out


def imports(name: str, path: Path, is_pkg: bool, known: set[str],
            ) -> list[tuple[str, bool, bool, int]]:
    """(imported singav module, at top level, for type checking only, line) for every import
    in the file."""
    tree = ast.parse(path.read_text(), str(path))
    top = {id(n) for n in tree.body}
    typing_only: set[int] = set()
    for n in tree.body:  # TYPE_CHECKING blocks and try/except at module level are top level too
        if isinstance(n, ast.If | ast.Try):
            top |= {id(m) for m in ast.walk(n)}
        if isinstance(n, ast.If) and "TYPE_CHECKING" in ast.unparse(n.test):
            typing_only |= {id(m) for m in ast.walk(n)}
    package = name if is_pkg else name.rpartition(".")[0]
    found = []
    for node in ast.walk(tree):
        targets: list[str] = []
        if isinstance(node, ast.Import):
            targets = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - node.level + 1]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            # "from pkg import name": the submodule pkg.name if it is one, else pkg itself
            targets = [f"{mod}.{a.name}" if f"{mod}.{a.name}" in known else mod
                       for a in node.names]
        for t in targets:
            if t == "singav" or t.startswith("singav.") or t.split(".")[0] in ("baselines",
                                                                                "viz"):
                found.append((t, id(node) in top, id(node) in typing_only, node.lineno))
    return found


def violations(root: Path, folders: dict[str, str]) -> list[str]:
    """Every upward import, every import of the top-level names ``baselines``/``viz``, and
    every cycle between modules."""
    mods = modules(root, folders)
    known = set(mods)
    graph: dict[str, set[str]] = {m: set() for m in mods}
    out = []
    for name, (path, is_pkg) in mods.items():
        for target, at_top, typing_only, line in imports(name, path, is_pkg, known):
            where = f"{path.relative_to(root)}:{line}"
            if target.split(".")[0] != "singav":
                out.append(f"{where}: imports the top-level name {target!r} (use singav.…)")
                continue
            lo, hi = layer(name), layer(target)
            if hi not in ALLOWED[lo]:
                out.append(f"{where}: {lo} module {name} imports {hi} module {target}")
            elif lo == "facade" and hi != "core" and at_top:
                out.append(f"{where}: the facade imports {target} at import time")
            if target in graph and target != name and not typing_only:
                graph[name].add(target)
    out += [f"import cycle: {' -> '.join(c)}" for c in cycles(graph)]
    return out


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components with more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    found: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in sorted(graph[v]):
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
                found.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return found


def test_layers_and_no_cycles():
    assert violations(ROOT, FOLDERS) == []


def test_every_subpackage_is_classified():
    names = set(modules(ROOT, FOLDERS))
    assert {"singav.arms.family", "singav.arms.puma", "singav.baselines.registry",
            "singav.experiments.runner", "singav.bench.suite", "singav.cli.reproduce",
            "singav.viz.export"} <= names
    assert layer("singav.separation") == "core" and layer("singav.arms.arm") == "core"
    assert layer("singav.viz.export") == "viz" and layer("singav.cli") == "cli"


def _tree(tmp_path: Path, files: dict[str, str]) -> Path:
    for rel, text in files.items():
        p = tmp_path / rel
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(text)
    return tmp_path


@pytest.mark.parametrize("source, expected", [
    ("from singav.experiments import runner\n", "core module singav.kernel imports experiments"),
    ("def f():\n    from singav import baselines\n", "core module singav.kernel imports baselines"),
    ("import viz\n", "top-level name 'viz'"),
    ("from singav.cli import main\n", "core module singav.kernel imports cli"),
])
def test_the_check_catches_an_upward_import(tmp_path, source, expected):
    root = _tree(tmp_path, {"singav/__init__.py": "", "singav/kernel.py": source,
                            "singav/experiments/__init__.py": "",
                            "singav/experiments/runner.py": "",
                            "singav/cli/__init__.py": "def main():\n    pass\n",
                            "baselines/__init__.py": ""})
    found = violations(root, FOLDERS)
    assert any(expected in v for v in found), found


def test_the_check_catches_a_cycle_hidden_in_a_function(tmp_path):
    root = _tree(tmp_path, {"singav/__init__.py": "", "singav/a.py": "from singav import b\n",
                            "singav/b.py": "def f():\n    from singav.a import x\n"})
    assert violations(root, {"singav": "singav"}) == ["import cycle: singav.a -> singav.b"]


def test_viz_may_not_import_the_harness(tmp_path):
    root = _tree(tmp_path, {"singav/__init__.py": "", "singav/experiments/__init__.py": "",
                            "viz/__init__.py": "from singav.experiments import x\n"})
    assert any("viz module singav.viz imports experiments" in v
               for v in violations(root, FOLDERS))


def test_utils_import_nothing_of_singav_above_them(tmp_path):
    root = _tree(tmp_path, {"singav/__init__.py": "", "singav/params.py": "",
                            "singav/utils/__init__.py": "",
                            "singav/utils/outdir.py": "from singav import params\n"})
    assert any("utils module singav.utils.outdir imports core module singav.params" in v
               for v in violations(root, FOLDERS))
