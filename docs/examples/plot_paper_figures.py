"""
The paper's figures from ``sphheat run``
========================================

The main job, ``bash examples/run_paper_cases.sh``, runs ``examples/cases/paper_r.toml`` and
``paper_n.toml`` through the ``sphheat`` command line, prints the error tables with
``examples/print_errors.py`` and draws the paper's figures with ``examples/paper_figures.py``:
probe histories, contours of ``T`` on the top face ``z = 1`` (Fig. 3) and ``Re1``, ``Re2``
over time.

**Run here at a small size:** the same case files with ``geometry.dx = 0.2`` instead of ``0.05``.
The full-size command is ``bash examples/run_paper_cases.sh`` (writes ``results/``).
"""

import re
import shutil
import subprocess
import tempfile
from pathlib import Path

import paper_figures
import print_errors

FIGURE_DIR = Path(tempfile.mkdtemp(prefix="sphheat_gallery_"))
cases = Path(paper_figures.__file__).parent / "cases"
sphheat = shutil.which("sphheat")
runs = []
for name in ("paper_r", "paper_n"):
    text = re.sub(r"(?m)^dx = .*$", "dx = 0.2", (cases / f"{name}.toml").read_text())
    case = FIGURE_DIR / f"{name}.toml"
    case.write_text(text)
    subprocess.run([sphheat, "run", str(case), "--out", str(FIGURE_DIR / name), "--quiet"], check=True)
    print(f"== {name} (dx = 0.2)")
    print_errors.main([str(FIGURE_DIR / name)])
    runs.append(FIGURE_DIR / name)

# %%
# The figures, drawn from the run folders (``probes.csv``, ``errors.csv``, ``series.pvd``):
for run in runs:
    paper_figures.draw(run)
