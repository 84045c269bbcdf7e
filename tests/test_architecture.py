"""The layer rule, checked on the source: utils ← core ← baselines ← experiments ← bench / cli;
viz on core only; no import cycle between modules; and the arm families' rooms.

Every import statement counts for the layers, at top level, inside functions and under
``TYPE_CHECKING``; for cycles every import counts except those under ``TYPE_CHECKING`` (made
for annotations only, never executed).
The folders ``baselines/`` and ``viz/`` install as ``singav.baselines`` and ``singav.viz``. The
package facade ``singav/__init__.py`` re-exports the core at import time and serves the solver
registry (``singav.solvers``) lazily from inside a function. ``singav.utils`` (when present) is
the lowest layer: it imports nothing else of singav and every layer may import it.

Families: each package ``singav/arms/<family>/`` is one arm family. Its private modules (a
name part starting with ``_``) are imported only from inside that folder; no family imports
another family; and no harness module (experiments, bench, cli, viz, baselines) reads a
family's own fields (``.dh``, ``.wrist_blocks``, an arm's DH lengths ``arm.a1 … arm.d6``, or
``.family.<name>`` for a name the :class:`~singav.arms.family.ArmFamily` interface does not
define): the harness asks the arm and the family's interface.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
#: source folder → installed package name
FOLDERS = {"singav": "singav", "baselines": "singav.baselines", "viz": "singav.viz"}
#: layer → the layers it may import from (every layer may import the utilities)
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
#: The layers above the core: they ask an arm and its family, never read a family's fields.
HARNESS = ("baselines", "viz", "experiments", "bench", "cli")
#: Attributes that belong to one family, read nowhere in the harness: the PUMA DH table and its
#: wrist blocks (on the arm or the family), and the arm's DH lengths.
FAMILY_FIELDS = ("dh", "wrist_blocks")
ARM_LENGTHS = ("a1", "a2", "a3", "d3", "d4", "d6")


def layer(module: str) -> str:
    """The layer of an installed module name."""
    if module == "singav":
        return "facade"
    for sub in ("utils", "baselines", "viz", "experiments", "bench", "cli"):
        if module == f"singav.{sub}" or module.startswith(f"singav.{sub}."):
            return sub
    return "core"


def family_of(module: str, families: set[str]) -> str | None:
    """The arm family (``singav.arms.<family>``) a module belongs to, or None."""
    parts = module.split(".")
    if len(parts) >= 3 and parts[:2] == ["singav", "arms"] and parts[2] in families:
        return parts[2]
    return None


def families_in(root: Path) -> set[str]:
    """The arm families of a source tree: the packages directly under ``singav/arms``."""
    arms = root / "singav" / "arms"
    return {p.parent.name for p in arms.glob("*/__init__.py")} if arms.is_dir() else set()


def family_interface(root: Path) -> set[str]:
    """The public names the ``ArmFamily`` class of ``singav/arms/family.py`` defines."""
    path = root / "singav" / "arms" / "family.py"
    if not path.is_file():
        return set()
    for node in ast.parse(path.read_text()).body:
        if isinstance(node, ast.ClassDef) and node.name == "ArmFamily":
            names = set()
            for item in node.body:
                if isinstance(item, ast.FunctionDef | ast.AsyncFunctionDef):
                    names.add(item.name)
                elif isinstance(item, ast.AnnAssign) and isinstance(item.target, ast.Name):
                    names.add(item.target.id)
                elif isinstance(item, ast.Assign):
                    names |= {t.id for t in item.targets if isinstance(t, ast.Name)}
            return {n for n in names if not n.startswith("_")}
    return set()


def _tail_name(node: ast.expr) -> str:
    """The last name of an expression like ``arm`` or ``self.arm`` (else ``""``)."""
    if isinstance(node, ast.Name):
        return node.id
    if isinstance(node, ast.Attribute):
        return node.attr
    return ""


def field_reads(path: Path, interface: set[str]) -> list[tuple[int, str]]:
    """(line, what) for every read of a family's own field in the file (module docstring)."""
    out = []
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if not isinstance(node, ast.Attribute):
            continue
        base = node.value
        if node.attr in FAMILY_FIELDS:
            out.append((node.lineno, f".{node.attr}"))
        elif node.attr in ARM_LENGTHS and "arm" in _tail_name(base):
            out.append((node.lineno, f"{_tail_name(base)}.{node.attr}"))
        elif (isinstance(base, ast.Attribute) and base.attr == "family"
              and node.attr not in interface):
            out.append((node.lineno, f".family.{node.attr}"))
    return out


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


def family_violations(name: str, target: str, where: str, families: set[str]) -> list[str]:
    """An import of a family's private module from outside its folder, or of another
    family's module from a family."""
    out = []
    home, fam = family_of(name, families), family_of(target, families)
    if fam is None:
        return out
    private = any(p.startswith("_") for p in target.split(".")[3:])
    if private and home != fam:
        out.append(f"{where}: {name} imports {target}, a private module of the {fam} family")
    if home is not None and home != fam:
        out.append(f"{where}: the {home} family module {name} imports {target} of the {fam} "
                   "family")
    return out


def violations(root: Path, folders: dict[str, str]) -> list[str]:
    """Every upward import, every import of the top-level names ``baselines``/``viz``, every
    family rule broken (module docstring), and every cycle between modules."""
    mods = modules(root, folders)
    known = set(mods)
    families = families_in(root)
    interface = family_interface(root)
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
            elif lo == "facade" and hi not in ("core", "utils") and at_top:
                out.append(f"{where}: the facade imports {target} at import time")
            out += family_violations(name, target, where, families)
            if target in graph and target != name and not typing_only:
                graph[name].add(target)
        if layer(name) in HARNESS:
            out += [f"{path.relative_to(root)}:{line}: {layer(name)} module {name} reads the "
                    f"family field {what} (ask the arm, or the ArmFamily interface)"
                    for line, what in field_reads(path, interface)]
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


def test_utils_is_the_lowest_layer(tmp_path):
    """singav.utils imports nothing else of singav; every layer (the facade too) may import it."""
    root = _tree(tmp_path, {"singav/__init__.py": "from singav.utils import outdir\n",
                            "singav/utils/__init__.py": "", "singav/utils/outdir.py": "",
                            "singav/utils/private_files.py": "from singav.utils import outdir\n",
                            "singav/core.py": "from singav.utils.outdir import x\n",
                            "singav/cli/__init__.py": "from singav.utils import private_files\n",
                            "viz/__init__.py": "from singav.utils import outdir\n",
                            "baselines/__init__.py": "import singav.utils.outdir\n"})
    assert violations(root, FOLDERS) == []
    (root / "singav/utils/outdir.py").write_text("from singav import core\n")
    assert any("utils module singav.utils.outdir imports core module singav.core" in v
               for v in violations(root, FOLDERS))


_FAMILY_TREE = {
    "singav/__init__.py": "", "singav/arms/__init__.py": "",
    "singav/arms/family.py": ("class ArmFamily:\n    name = 'x'\n"
                              "    def factors(self, arm, q):\n        pass\n"),
    "singav/arms/catalogue.py": "from singav.arms.puma import PumaDH\n",
    "singav/arms/puma/__init__.py": "from singav.arms.puma._kernels import k\n",
    "singav/arms/puma/_kernels.py": "", "singav/arms/puma/kinematics.py": "",
    "singav/arms/ur/__init__.py": "", "singav/arms/ur/_kernels.py": "",
    "singav/experiments/__init__.py": "",
}


def test_families_may_use_their_own_private_modules(tmp_path):
    root = _tree(tmp_path, _FAMILY_TREE)
    assert violations(root, FOLDERS) == []


@pytest.mark.parametrize("path, source, expected", [
    ("singav/experiments/run.py", "from singav.arms.puma._kernels import separated_dh\n",
     "imports singav.arms.puma._kernels, a private module of the puma family"),
    ("singav/separation.py", "def f():\n    from singav.arms.ur import _kernels\n",
     "imports singav.arms.ur._kernels, a private module of the ur family"),
    ("singav/arms/ur/family.py", "from singav.arms.puma import kinematics\n",
     "the ur family module singav.arms.ur.family imports singav.arms.puma.kinematics of the "
     "puma family"),
])
def test_the_check_catches_a_family_import(tmp_path, path, source, expected):
    root = _tree(tmp_path, {**_FAMILY_TREE, path: source})
    found = violations(root, FOLDERS)
    assert any(expected in v for v in found), found


@pytest.mark.parametrize("source, expected", [
    ("def f(arm):\n    return arm.dh.d3\n", "reads the family field .dh"),
    ("def f(s):\n    return s.arm.family.dh\n", "reads the family field .dh"),
    ("def f(arm, q):\n    return arm.wrist_blocks(q)\n", "reads the family field .wrist_blocks"),
    ("def f(arm):\n    return arm.a2\n", "reads the family field arm.a2"),
    ("def f(arm):\n    return arm.family.pattern.a2\n", "reads the family field .family.pattern"),
])
def test_the_check_catches_a_harness_reading_a_family_field(tmp_path, source, expected):
    root = _tree(tmp_path, {**_FAMILY_TREE, "singav/experiments/run.py": source})
    found = violations(root, FOLDERS)
    assert any(f"experiments module singav.experiments.run {expected}" in v for v in found), found


def test_the_harness_may_ask_the_family_interface(tmp_path):
    """Names ArmFamily defines pass; so do lengths of what is not an arm (a Sizing's a2)."""
    source = ("def f(arm, q, s):\n    arm.family.factors(arm, q)\n"
              "    return arm.family.name, s.a2\n")
    root = _tree(tmp_path, {**_FAMILY_TREE, "singav/experiments/run.py": source})
    assert violations(root, FOLDERS) == []


def test_the_real_tree_has_its_families_and_an_interface():
    assert families_in(ROOT) == {"puma", "srs", "ur"}
    assert {"configuration_with_factors", "track_ik", "separated", "parameters",
            "closed_form"} <= family_interface(ROOT)
