"""The API reference lists every public name of sphheat_core (docs/api.md, completed at build time
by docs/_ext/api_names.py), and every name it documents exists in the module."""

import sys
from pathlib import Path

import pytest

import sphheat_core as sh

DOCS = Path(__file__).resolve().parents[2] / "docs"
sys.path.insert(0, str(DOCS / "_ext"))
import api_names  # noqa: E402

PAGE = (DOCS / "api.md").read_text()


def test_the_name_list_is_the_modules():
    """Truth: dir() of the module and its submodules, spelled out for the names a user meets first."""
    names = api_names.public_names()
    for name in ("sphheat_core.Solver", "sphheat_core.shapes.Box", "sphheat_core.shapes.Cylinder",
                 "sphheat_core.shapes.Sphere", "sphheat_core.surface_cloud", "sphheat_core.STEFAN_BOLTZMANN",
                 "sphheat_core.exact.case_r", "sphheat_core.paper_solver", "sphheat_core.PROBES"):
        assert name in names
    top = {n for n in dir(sh) if not n.startswith("_")} - set(api_names.SUBMODULES)
    assert {n.split(".")[1] for n in names if n.count(".") == 1} == top


def test_every_public_name_is_on_the_built_page():
    """The page as Sphinx reads it (MARKER replaced) documents every public name."""
    assert api_names.MARKER in PAGE
    assert api_names.missing(api_names.complete(PAGE)) == []


def test_the_hand_written_sections_cover_the_module_today():
    """A new name lands in 'Other names' until a section documents it by hand; this names it."""
    assert api_names.missing(PAGE) == [], "add these to a section of docs/api.md"


def test_every_documented_name_exists():
    for name in sorted(api_names.documented(PAGE)):
        api_names.resolve(name)  # AttributeError names a stale entry


def test_a_missing_name_is_generated():
    """Remove one entry: the completed page gets it back under 'Other names'."""
    page = PAGE.replace(".. autofunction:: sphheat_core.surface_cloud\n", "")
    assert api_names.missing(page) == ["sphheat_core.surface_cloud"]
    done = api_names.complete(page)
    assert "## Other names" in done and ".. autofunction:: sphheat_core.surface_cloud" in done
    with pytest.raises(AttributeError):
        api_names.resolve("sphheat_core.no_such_name")
