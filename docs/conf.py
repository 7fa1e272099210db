"""Sphinx configuration of the sphheat manual (MyST Markdown pages, autodoc, sphinx-gallery).

Build:  python -m sphinx -W --keep-going -b html docs docs/_build/html
(needs the package installed: pip install .[docs]).
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "2")  # before NumPy starts its BLAS threads
os.environ.setdefault("MPLBACKEND", "Agg")

import sphheat_core  # noqa: E402

DOCS = Path(__file__).resolve().parent
ROOT = DOCS.parent
sys.path.insert(0, str(DOCS / "_ext"))  # the gallery's image scraper, KaTeX, the API name list
sys.path.insert(0, str(ROOT / "examples"))  # the example scripts the gallery runs

project = "sphheat"
author = "the sphheat authors"
copyright = "the sphheat authors, MIT licence"
release = version = sphheat_core.__version__

extensions = [
    "myst_parser",
    "sphinx.ext.autodoc",
    "sphinx.ext.napoleon",
    "katex_offline",  # math rendered by KaTeX shipped with the pages (no network needed)
    "sphinx_gallery.gen_gallery",
]

source_suffix = {".md": "markdown", ".rst": "restructuredtext"}
exclude_patterns = ["_build", "_ext", "examples", "gallery/*.md5", "gallery/*.py", "gallery/*.ipynb",
                    "gallery/*.zip", "gallery/*.json"]
myst_enable_extensions = ["dollarmath", "colon_fence"]
myst_heading_anchors = 3
nitpicky = False
html_math_renderer = "katex"

html_theme = "alabaster"
html_title = f"sphheat {release}"
html_static_path: list[str] = []
html_theme_options = {"description": "meshless particle solver for transient heat conduction",
                      "fixed_sidebar": False, "page_width": "1160px", "sidebar_width": "230px"}
highlight_language = "none"  # unlabelled blocks are shell commands and program output

# API reference: the binding's docstrings are numpydoc; napoleon turns them into fields.
autodoc_default_options = {"members": True, "undoc-members": True, "member-order": "bysource"}
napoleon_numpy_docstring = True
napoleon_google_docstring = False
napoleon_use_rtype = False

# The API reference lists every public name of the module (docs/_ext/api_names.py).
import api_names  # noqa: E402


def _complete_api_page(app, docname, source):
    if docname == "api":
        source[0] = api_names.complete(source[0])


def setup(app):
    app.connect("source-read", _complete_api_page)


# Examples gallery: each docs/examples/plot_*.py runs one script of examples/ at a small size and
# shows the figures it writes (collected by png_scraper.py from the folder it names).
from png_scraper import PngScraper  # noqa: E402

sphinx_gallery_conf = {
    "examples_dirs": "examples",
    "gallery_dirs": "gallery",
    "filename_pattern": r"/plot_",
    "image_scrapers": (PngScraper(),),
    "download_all_examples": False,
    "remove_config_comments": True,
    "abort_on_example_error": True,
    "plot_gallery": "True",
    "within_subsection_order": "FileNameSortKey",
    "show_memory": False,
    "min_reported_time": 1e9,
    "write_computation_times": False,
}
