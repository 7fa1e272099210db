"""The API reference cannot fall behind the module: the public names of ``sphheat_core``, read from
the module itself, and the autodoc entries for those that ``docs/api.md`` does not document by hand.

``conf.py`` replaces the line ``MARKER`` of api.md with those entries when Sphinx reads the page,
so a name added to the module appears in the manual at the next build; the test
``tests/python/test_api_reference.py`` checks the list and that every hand-written entry exists.
"""

from __future__ import annotations

import inspect
import re
import types

import sphheat_core

MARKER = "<!-- api_names: the public names not documented above -->"
SUBMODULES = ("exact", "shapes", "paper")  # documented member by member


def _public(module, own_only: bool = False) -> list[str]:
    names = getattr(module, "__all__", None) or [n for n in dir(module) if not n.startswith("_")]
    if own_only:  # a Python module: the names it defines, not those it imports
        names = [n for n in names if inspect.getmodule(getattr(module, n)) in (module, None)
                 and not isinstance(getattr(module, n), types.ModuleType)
                 and getattr(getattr(module, n), "__module__", module.__name__) == module.__name__]
    return sorted(names)


def public_names() -> list[str]:
    """Every public name a user reaches: sphheat_core.X, and the members of its submodules as
    sphheat_core.exact.Y, sphheat_core.shapes.Y, sphheat_core.paper.Y (names the submodule itself
    defines; a name the top level re-exports is listed there)."""
    top = [f"sphheat_core.{n}" for n in _public(sphheat_core) if n not in SUBMODULES]
    subs = []
    for sub in SUBMODULES:
        module = getattr(sphheat_core, sub)
        own = getattr(module, "__file__", None) is not None
        subs += [f"sphheat_core.{sub}.{n}" for n in _public(module, own) if not hasattr(sphheat_core, n)]
    return top + subs


def documented(text: str) -> set[str]:
    """The names a page documents: the targets of its auto* directives, and the members of the
    modules it documents with ``automodule`` and ``:members:``."""
    names = set(re.findall(r"^\.\. (?:auto\w+|py:\w+):: ([\w.]+)", text, flags=re.M))
    for module in re.findall(r"^\.\. automodule:: ([\w.]+)\n(?:   .*\n)*?   :members:", text, flags=re.M):
        obj = resolve(module)
        names.update(f"{module}.{n}" for n in _public(obj))
    return names


def resolve(name: str):
    """The object a dotted sphheat_core name stands for (AttributeError when there is none)."""
    obj = sphheat_core
    for part in name.split(".")[1:]:
        obj = getattr(obj, part)
    return obj


def directive(name: str) -> str:
    obj = resolve(name)
    if isinstance(obj, type):
        return f".. autoclass:: {name}\n   :members:\n   :undoc-members:\n"
    if callable(obj):
        return f".. autofunction:: {name}\n"
    return f".. py:data:: {name}\n   :value: {obj!r}\n"  # autodata would show the type's docstring


def missing(text: str) -> list[str]:
    """The public names the page does not document, under that name or another for the same
    object (``sphheat_core.PROBES`` is ``sphheat_core.paper.PROBES``)."""
    have = documented(text)
    same = {id(resolve(n)) for n in have if not isinstance(resolve(n), (int, float, str))}
    return [n for n in public_names() if n not in have and id(resolve(n)) not in same]


def complete(text: str) -> str:
    """The page with the entries of the names it lacks in place of MARKER."""
    names = missing(text)
    block = ""
    if names:
        block = ("## Other names\n\nListed from the module at build time (no hand-written section "
                 "names them yet).\n\n```{eval-rst}\n" + "\n".join(directive(n) for n in names) + "```\n")
    return text.replace(MARKER, block)
