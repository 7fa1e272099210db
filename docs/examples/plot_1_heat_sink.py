"""
A heat sink from an STL file
============================

The finned aluminium heat sink of ``examples/heat_sink`` (``heat_sink.stl``, in millimetres:
a 40 x 30 x 5 mm base with five fins 2 mm thick and 20 mm tall). 24 W enter through the base
(``q = 2e4 W/m^2``), every other face is cooled by air (``alpha = 100 W/m^2 K`` to 20 °C);
k = 200 W/m K. Solved to its steady state with ``solve_steady(linear_solver="direct")``.

**Size:** dx = 1 mm (16,926 particles), the size of the manual's front page; with the defaults
the coarser spacings 1.25-2 mm are refused at the fin roots (see *Limitations*). Command:
``python examples/part_figures.py --parts heat_sink``. The transient run through
``sphheat run`` is ``python examples/heat_sink/run_heat_sink.py``.
"""

import tempfile

import part_figures

FIGURE_DIR = tempfile.mkdtemp(prefix="sphheat_gallery_")
(row,) = part_figures.main(["--parts", "heat_sink", "--out", FIGURE_DIR])
