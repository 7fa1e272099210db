"""sphinx-gallery image scraper for the example scripts, which save their figures as PNG files.

A gallery page sets ``FIGURE_DIR`` (a folder) in its globals; after each code block, the PNGs that
appeared there since the last block are copied into the gallery and shown under the block.
"""

from __future__ import annotations

import shutil
from pathlib import Path

from sphinx_gallery.scrapers import figure_rst


class PngScraper:
    def __init__(self) -> None:
        self.seen: set[Path] = set()

    def __repr__(self) -> str:  # sphinx-gallery hashes the configuration by repr
        return "PngScraper()"

    def __call__(self, block, block_vars, gallery_conf) -> str:
        folder = block_vars["example_globals"].get("FIGURE_DIR")
        if folder is None:
            return ""
        new = sorted((p for p in Path(folder).rglob("*.png") if p.resolve() not in self.seen),
                     key=lambda p: (p.stat().st_mtime_ns, p.name))  # in the order they were drawn
        images = []
        for png, target in zip(new, block_vars["image_path_iterator"]):
            self.seen.add(png.resolve())
            shutil.copyfile(png, target)
            images.append(target)
        return figure_rst(images, gallery_conf["src_dir"]) if images else ""
