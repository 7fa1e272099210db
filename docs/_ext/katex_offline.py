"""Math in the manual without a network: KaTeX from Debian's ``libjs-katex``, shipped with the pages.

Sphinx's default renderer loads MathJax from a CDN, so a local build read offline shows raw
LaTeX. This extension registers a ``katex`` math renderer (the HTML of Sphinx's MathJax writer:
``\\(...\\)`` in ``span.math``, ``\\[...\\]`` in ``div.math``), copies KaTeX's script, style sheet,
auto-render script and WOFF2 fonts into ``_static/katex`` and loads them on the pages with math.

KaTeX is looked for in ``$SPHHEAT_KATEX_DIR``, then ``/usr/share/javascript/katex`` (Debian:
``apt-get install libjs-katex``; ``.ci/setup`` installs it).
"""

from __future__ import annotations

import os
import shutil
from pathlib import Path

from sphinx.errors import ExtensionError
from sphinx.ext.mathjax import html_visit_displaymath, html_visit_math

CANDIDATES = ("/usr/share/javascript/katex",)
FILES = ("katex.min.js", "katex.min.css", "contrib/auto-render.js")

RENDER = """document.addEventListener("DOMContentLoaded", function () {
  renderMathInElement(document.body, {
    delimiters: [{left: "\\\\[", right: "\\\\]", display: true}, {left: "\\\\(", right: "\\\\)", display: false}],
    throwOnError: false
  });
});"""


def katex_dir() -> Path:
    """The folder holding katex.min.js; raises ExtensionError naming the package when none does."""
    env = os.environ.get("SPHHEAT_KATEX_DIR")
    for folder in ([env] if env else []) + list(CANDIDATES):
        if (Path(folder) / "katex.min.js").is_file():
            return Path(folder)
    raise ExtensionError("KaTeX not found (math would show as raw LaTeX): apt-get install libjs-katex, "
                         "or set SPHHEAT_KATEX_DIR to a folder with katex.min.js, katex.min.css, "
                         "contrib/auto-render.js and fonts/")


def copy_katex(app, exception) -> None:
    if exception is not None or app.builder.format != "html":
        return
    src, dst = katex_dir(), Path(app.outdir) / "_static" / "katex"
    (dst / "contrib").mkdir(parents=True, exist_ok=True)
    (dst / "fonts").mkdir(exist_ok=True)
    for name in FILES:
        shutil.copyfile(src / name, dst / name)
    for font in (src / "fonts").glob("*.woff2"):  # every browser KaTeX supports reads WOFF2
        shutil.copyfile(font, dst / "fonts" / font.name)


def add_assets(app, pagename, templatename, context, doctree) -> None:
    if app.builder.format != "html" or app.builder.math_renderer_name != "katex":
        return
    if context.get("has_maths_elements", False):
        app.builder.add_css_file("katex/katex.min.css")
        app.builder.add_js_file("katex/katex.min.js", defer="defer")
        app.builder.add_js_file("katex/contrib/auto-render.js", defer="defer")
        app.builder.add_js_file(None, body=RENDER)


def setup(app):
    katex_dir()  # fail at the start of the build, not after it
    app.add_html_math_renderer("katex", (html_visit_math, None), (html_visit_displaymath, None))
    app.connect("html-page-context", add_assets)
    app.connect("build-finished", copy_katex)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
