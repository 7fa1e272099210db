"""
Heat balance of case N
======================

``examples/heat_balance.py`` measures how much of the heat that enters the cube (unit flux into
six faces of area 4: 24 per unit time) the discrete body gains. The script prints a table; the
plot below draws its rows.

**Run here at a small size:** ``dx = 0.25`` and ``0.2`` instead of ``0.2, 0.1, 0.05``. Full size:
``python examples/heat_balance.py`` (figures on the verification page *Heat balance*).
"""

import tempfile
from pathlib import Path

import matplotlib.pyplot as plt

import heat_balance

FIGURE_DIR = tempfile.mkdtemp(prefix="sphheat_gallery_")
rows = heat_balance.main(["--dx", "0.25", "0.2"])

fig, ax = plt.subplots(figsize=(5, 3.5))
dx, rate = zip(*rows)
ax.loglog(dx, [abs(r - 24) for r in rate], "o-", label="|gain rate - 24|")
ax.set_xlabel("dx")
ax.set_ylabel("heat balance gap")
ax.set_title("case N, positive scheme, t = 0.2")
ax.legend()
fig.tight_layout()
fig.savefig(Path(FIGURE_DIR) / "heat_balance.png", dpi=100)
plt.close(fig)
