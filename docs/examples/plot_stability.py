"""
Stability: the rightmost eigenvalues
====================================

``examples/stability.py`` computes the rightmost eigenvalues of the semi-discrete operator ``A``
(``dT/dt = A T + b``) and says where the rightmost mode lives. The plot below shows the whole
dense spectrum of both schemes for case R: the paper's scheme has eigenvalues with a positive real
part (growing modes), the positive scheme has none.

**Run here at a small size:** ``dx = 0.25`` (729 particles), case R, type II neighbours
``known``, the script's rightmost eigenvalues by ARPACK and the plotted spectra dense. Full size: ``python examples/stability.py --dx 0.2 0.1 0.05`` (13 minutes;
table on the verification page *Stability*).
"""

import tempfile
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

import stability
from sphheat_core import paper_solver

FIGURE_DIR = tempfile.mkdtemp(prefix="sphheat_gallery_")
stability.main(["--dx", "0.25", "--cases", "R", "--type-ii", "known", "--dense-max", "0"])

# %%
# The dense spectra, drawn from ``s.semi_discrete_operator()``:
fig, axes = plt.subplots(1, 2, figsize=(10, 4))
for scheme, marker in (("paper", "x"), ("positive", ".")):
    A, b = paper_solver("R", dx=0.25, scheme=scheme).semi_discrete_operator()
    ev = np.linalg.eigvals(A.toarray())
    for ax in axes:
        ax.plot(ev.real, ev.imag, marker, ms=4, label=f"{scheme}: max Re = {ev.real.max():+.3f}")
for ax, title in zip(axes, ("all eigenvalues", "near the imaginary axis")):
    ax.axvline(0.0, color="k", lw=0.8)
    ax.set_xlabel("Re(lambda)")
    ax.set_ylabel("Im(lambda)")
    ax.set_title(f"case R, dx = 0.25: {title}")
    ax.legend(fontsize=8)
axes[1].set_xlim(-4.0, 1.0)
fig.tight_layout()
fig.savefig(Path(FIGURE_DIR) / "spectra.png", dpi=100)
plt.close(fig)
