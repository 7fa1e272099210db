"""
The paper's two cases from Python
=================================

``examples/paper_cases.py`` solves the paper's cube ``[-1, 1]^3`` cooling by convection (case R)
and heated by a unit flux (case N), prints ``Re1`` and ``Re2`` (paper eq. 17) and the probe
temperatures, and draws the probe histories (paper Figs. 2 and 5) and the errors over time
(Figs. 4 and 6).

**Run here at a small size:** ``dx = 0.2`` (1,331 particles) instead of the paper's ``0.05``, so
the errors are about ten times the paper's. The full-size command is
``python examples/paper_cases.py`` (about 40 s); its table is in the verification pages.
"""

import tempfile

import paper_cases

FIGURE_DIR = tempfile.mkdtemp(prefix="sphheat_gallery_")
results = paper_cases.main(["--dx", "0.2", "--out", FIGURE_DIR])
