"""
Wall times
==========

``examples/benchmark.py`` times the set-up and the forward Euler steps of case R per scheme and
thread count, and prints medians with ratios against the first row, measured in the same run.

**Run here at a small size:** ``dx = 0.2``, 5 steps, 1 repeat, so the figures below are only
indicative (and depend on the machine building the docs). Full size:
``python examples/benchmark.py --schemes positive paper damped`` (table on the page
*Performance*). The plot draws the rows printed.
"""

import tempfile
from pathlib import Path

import matplotlib.pyplot as plt

import benchmark

FIGURE_DIR = tempfile.mkdtemp(prefix="sphheat_gallery_")
rows = benchmark.main(["--dx", "0.2", "--threads", "1", "2", "--steps", "5", "--repeats", "1"])

fig, ax = plt.subplots(figsize=(5, 3.5))
labels = [f"{r['scheme']}\n{r['threads']} thr" for r in rows]
ax.bar(labels, [1e3 * r["step"] for r in rows])
ax.set_ylabel("ms per step")
ax.set_title("case R, dx = 0.2 (small size)")
fig.tight_layout()
fig.savefig(Path(FIGURE_DIR) / "benchmark.png", dpi=100)
plt.close(fig)
