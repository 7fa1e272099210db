"""
A CSG part: a plate with two bores
==================================

A steel plate 80 x 50 x 10 mm with two through bores, built from shapes:
``Box - Cylinder - Cylinder`` (each bore's side renamed ``oil`` and ``pin``). Hot oil at 120 °C
flows through the left bore (convection, ``alpha = 500 W/m^2 K``), a cooled pin holds the right
bore at 20 °C, and air cools the outside (``alpha = 10 W/m^2 K``, 20 °C); k = 45 W/m K.
Solved to its steady state.

**Size:** dx = 2 mm (6,079 particles). Command: ``python examples/part_figures.py --parts plate``
(add ``--dx-mm 1`` for a finer cloud).
"""

import tempfile

import part_figures

FIGURE_DIR = tempfile.mkdtemp(prefix="sphheat_gallery_")
(row,) = part_figures.main(["--parts", "plate", "--out", FIGURE_DIR])
