"""
Long runs: the positive scheme against the paper's
==================================================

``examples/long_runs.py`` runs case R well past the paper's end time and plots ``Re1`` and ``Re2``
over time for each scheme. The paper's scheme has growing modes at edges and corners; the
positive scheme cannot grow.

**Run here at a small size:** ``dx = 0.25`` to ``t = 1`` instead of ``dx = 0.05`` to ``t = 2``;
at this coarse size the paper scheme's growth (rate about ``0.014 / dx^2``) is still slow. The
full-size commands and figures are on the verification page *Long runs*:
``python examples/long_runs.py --dx 0.05 --t-end 2 --dt 1e-3 --plot``.
"""

import tempfile

import long_runs

FIGURE_DIR = tempfile.mkdtemp(prefix="sphheat_gallery_")
results = long_runs.main(["--dx", "0.25", "--t-end", "1", "--dt", "2e-3", "--samples", "10",
                          "--out", FIGURE_DIR, "--plot"])
