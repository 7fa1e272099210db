"""
A surface part: an L-bracket from an OBJ file
=============================================

An aluminium L-bracket (a 40 x 20 x 5 mm foot and a 5 x 20 x 30 mm upright), written as an OBJ
file with three groups: ``pad`` (the foot's end face), ``top`` (the top of the upright) and
``rest``. 5 W enter through the pad, the top is held at 20 °C, every other face is insulated;
k = 200 W/m K. Solved to its steady state. The temperature falls along the conduction path
through the corner: about ``P L / (k A) = 5 W x 0.06 m / (200 W/m K x 1e-4 m^2) = 15 K``.

**Size:** dx = 1 mm (8,316 particles). Command: ``python examples/part_figures.py --parts bracket``.
"""

import tempfile

import part_figures

FIGURE_DIR = tempfile.mkdtemp(prefix="sphheat_gallery_")
(row,) = part_figures.main(["--parts", "bracket", "--out", FIGURE_DIR])
