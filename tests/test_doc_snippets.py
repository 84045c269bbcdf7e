"""Every ```python block of README.md and docs/*.md runs against the installed package.

Each file's blocks run in one subprocess (one fresh namespace per block) from a temporary
folder outside the checkout, as a user who installed singav
would run them: ``import viz`` from the repository root fails there. A block that is not meant
to run (it needs the user's own file, or it blocks) is marked by an HTML comment
``<!-- no-run: reason -->`` on the line before its fence; :data:`NO_RUN` lists those blocks, so
marking one more is a change of this test too.
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path
from typing import NamedTuple

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
MARK = re.compile(r"^<!--\s*no-run:\s*(?P<reason>.*?)\s*-->\s*$")

#: The blocks marked not to run: (file relative to the checkout, the block's first code line).
NO_RUN = {
    ("README.md", 'arm = singav.from_urdf("my_arm.urdf", "tool0")   # the file as your lab has it'),
    ("docs/robots.md", 'arm = singav.from_urdf("ur5e_calibrated.urdf", "tool0")   # a true arm: '
                       "a calibrated UR5e"),
    ("docs/scenarios.md", "from singav.experiments import scenarios"),
    ("docs/viz.md", "with viz.serve(arm, t, runs, desired=desired) as viewer:   # 127.0.0.1 only"),
}


class Block(NamedTuple):
    """One fenced python block: its file, first code line number (1-based), code, and the
    reason of its no-run mark (None when it runs).
    """

    file: str
    line: int
    code: str
    no_run: str | None


def blocks(path: Path) -> list[Block]:
    """The ```python blocks of the Markdown file ``path``, in order."""
    lines = path.read_text().splitlines()
    out, i = [], 0
    while i < len(lines):
        if lines[i].strip() == "```python":
            j = i + 1
            while lines[j].strip() != "```":
                j += 1
            mark = MARK.match(lines[i - 1].strip()) if i > 0 else None
            out.append(Block(path.relative_to(ROOT).as_posix(), i + 2,
                             "\n".join(lines[i + 1:j]) + "\n",
                             mark.group("reason") if mark else None))
            i = j
        i += 1
    return out


#: Runs each block of a JSON list [[label, code], ...] in its own namespace; prints the label
#: and the traceback of the first that fails, exit status 1.
RUNNER = """
import json, sys, traceback
for label, code in json.load(open(sys.argv[1])):
    try:
        exec(compile(code, label, "exec"), {"__name__": "__main__"})
    except BaseException:
        print("FAILED", label)
        traceback.print_exc()
        sys.exit(1)
    print("ran", label)
"""


def _env(tmp_path: Path) -> dict[str, str]:
    keep = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONSTARTUP")}
    return {**keep, "MPLBACKEND": "Agg", "HOME": os.environ.get("HOME", str(tmp_path))}


def test_blocks_are_found_and_marks_listed():
    found = [b for p in DOCS for b in blocks(p)]
    assert len(found) >= 10, found
    marked = {(b.file, b.code.splitlines()[0]) for b in found if b.no_run is not None}
    assert marked == NO_RUN
    assert all(b.no_run for b in found if b.no_run is not None)  # each says why


def test_import_viz_from_outside_the_checkout_fails(tmp_path):
    r = subprocess.run([sys.executable, "-c", "import viz"], cwd=tmp_path, env=_env(tmp_path),
                       capture_output=True, text=True, timeout=60)
    assert r.returncode != 0 and "No module named 'viz'" in r.stderr, r.stderr


@pytest.mark.parametrize("doc", [p.relative_to(ROOT).as_posix() for p in DOCS
                                 if any(b.no_run is None for b in blocks(p))])
def test_doc_blocks_run(doc, tmp_path):
    todo = [(f"{b.file}:{b.line}", b.code) for b in blocks(ROOT / doc) if b.no_run is None]
    spec = tmp_path / "blocks.json"
    spec.write_text(json.dumps(todo))
    work = tmp_path / "work"
    work.mkdir()
    r = subprocess.run([sys.executable, "-c", RUNNER, str(spec)], cwd=work,
                       env=_env(tmp_path), capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-6000:]
    assert [ln.split(" ", 1)[1] for ln in r.stdout.splitlines() if ln.startswith("ran ")] \
        == [label for label, _ in todo]
