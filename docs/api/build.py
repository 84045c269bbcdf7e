"""Build the API reference from the docstrings with pdoc (``pip install '.[test]'``).

    python docs/api/build.py [OUT_DIR]     # default: docs/api/html (not committed)

Google-style docstrings; pages for the public packages below (their submodules follow their
``__all__``). Two adjustments make pdoc resolve what Python itself resolves: the constructors
of NamedTuple results are given their class's module (Python creates them in a module of their
own, so pdoc could not evaluate their postponed annotations), and the names ``singav`` serves
lazily from the solver registry (``singav.solvers``, ``singav.solver_factories``) are looked up
once before rendering.
"""

from __future__ import annotations

import importlib
import sys
from pathlib import Path

#: The documented packages and modules, in the order of the index page.
MODULES = [
    "singav",
    "singav.separation",
    "singav.params",
    "singav.reciprocals",
    "singav.spatial",
    "singav.solver",
    "singav.exceptions",
    "singav.arms",
    "singav.experiments",
    "singav.experiments.paths",
    "singav.experiments.simulate",
    "singav.experiments.trajectory",
    "singav.baselines",
    "singav.viz",
]


def _prepare() -> None:
    import singav

    for name in singav._REGISTRY_NAMES:  # lazily served names: resolve them once
        setattr(singav, name, getattr(singav, name))
    for modname in MODULES:
        mod = importlib.import_module(modname)
        for obj in list(vars(mod).values()):
            new = getattr(obj, "__new__", None)
            if (isinstance(obj, type) and issubclass(obj, tuple) and hasattr(obj, "_fields")
                    and getattr(new, "__module__", "").startswith("namedtuple_")):
                new.__module__ = obj.__module__


def build(out: str | Path) -> list[Path]:
    """Write the HTML reference into ``out``; returns the pages written."""
    import pdoc
    import pdoc.render

    out = Path(out)
    _prepare()
    pdoc.render.configure(docformat="google", show_source=False)
    pdoc.pdoc(*MODULES, output_directory=out)
    return sorted(out.rglob("*.html"))


if __name__ == "__main__":
    pages = build(sys.argv[1] if len(sys.argv) > 1 else Path(__file__).parent / "html")
    print(f"wrote {len(pages)} pages into {pages[0].parent}")
