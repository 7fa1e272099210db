"""The documentation is tested: the README's example runs, the docstring examples run, every public
name has a docstring, the type stubs match the module, the case-file table is the parser's own key
list, and the link checker of the built manual finds broken links. (The manual itself is built
with warnings as errors, and its links checked, by docs/build.sh inside tests/run_all.sh.)"""

import doctest
import re
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest

import cubes
import sphheat_core as sh
import sphheat_core._core as core

ROOT = Path(__file__).resolve().parents[2]
DOCS = ROOT / "docs"
SPHHEAT = shutil.which("sphheat")
needs_cli = pytest.mark.skipif(SPHHEAT is None, reason="the sphheat executable is not on PATH (pip install .)")


def code_blocks(path: Path, lang: str) -> list[str]:
    """The fenced code blocks of one language in a Markdown file."""
    return re.findall(rf"^```{lang}\n(.*?)^```$", path.read_text(), flags=re.M | re.S)


# ---------------------------------------------------------------------------------------------
# Examples in the text


def test_readme_python_example_runs_and_prints_what_it_says(capsys):
    """The README's Python example, run as it stands; the manual's first run is the same code."""
    (block,) = code_blocks(ROOT / "README.md", "python")
    assert block in code_blocks(DOCS / "getting-started.md", "python")
    namespace: dict = {}
    exec(compile(block, "README.md", "exec"), namespace)
    out = capsys.readouterr().out
    # README states the printed line; it is measured (9261 particles, default compact supports:
    # Re1 0.026 %, Re2 0.053 %; they were 0.237 % and 0.318 % with the fixed support of 2h).
    stated = re.search(r"It prints `([^`]*)`", (ROOT / "README.md").read_text()).group(1)
    assert out.strip() == stated
    # Besides the exact line: near the exact solution (bounds 1.5x the measured values).
    assert namespace["re1"] < 1.5 * 0.00026 and namespace["re2"] < 1.5 * 0.00053


def test_docstring_examples_run():
    """Every >>> example in the binding's docstrings (help(sh.Solver.advance) and friends)."""
    finder, runner = doctest.DocTestFinder(), doctest.DocTestRunner(optionflags=doctest.ELLIPSIS)
    tests = [t for obj in (core, core.Solver, core.exact, sh.paper) for t in finder.find(obj, globs={})]
    assert sum(len(t.examples) for t in tests) >= 10
    for t in tests:
        runner.run(t)
    assert runner.summarize(verbose=False).failed == 0


def _public(obj):
    return [(n, getattr(obj, n)) for n in dir(obj) if not n.startswith("_")]


def test_every_public_name_has_a_docstring():
    """Sphinx -W does not fail on a missing docstring; this does. pybind11 puts the signature on
    the first line, so a documented name has more than that."""
    missing = []
    for owner in (core, core.exact, core.shapes, core.shapes.Shape, core.Solver):
        for name, obj in _public(owner):
            if isinstance(obj, type(core.exact)) or isinstance(obj, core.ParticleClass):
                continue  # the submodule is checked itself; enum values share the enum's doc
            doc = (obj.fget.__doc__ if isinstance(obj, property) else obj.__doc__) or ""
            body = [ln for ln in doc.splitlines()[1:] if ln.strip()] if re.match(r"\w+\(", doc) else doc.splitlines()
            if not body:
                missing.append(f"{owner.__name__}.{name}")
    assert not missing, f"no docstring: {missing}"
    # Methods that take or return data say so in numpydoc sections.
    for name in ("advance", "step", "set_material", "set_flux", "set_convection", "set_temperature", "box",
                 "semi_discrete_operator", "gradient_operator", "flux", "stable_dt"):
        doc = getattr(core.Solver, name).__doc__
        assert "Parameters\n" in doc or "Returns\n" in doc, name


# ---------------------------------------------------------------------------------------------
# Type stubs


def test_stubs_are_what_stubgen_writes_for_the_module(tmp_path):
    """The committed stubs equal pybind11-stubgen's output for the installed module
    (after changing python/bindings.cpp: pip install . && bash python/make_stubs.sh)."""
    pytest.importorskip("pybind11_stubgen")
    subprocess.run([sys.executable, "-m", "pybind11_stubgen", "sphheat_core._core", "-o", str(tmp_path),
                    "--numpy-array-wrap-with-annotated", "--exit-code"], cwd=tmp_path, check=True,
                   capture_output=True, text=True)
    made = tmp_path / "sphheat_core" / "_core"
    committed = ROOT / "python" / "sphheat_core" / "_core"
    names = sorted(p.name for p in made.glob("*.pyi"))
    assert names == ["__init__.pyi", "exact.pyi", "shapes.pyi"]
    assert names == sorted(p.name for p in committed.glob("*.pyi"))
    for name in names:
        assert (committed / name).read_text() == (made / name).read_text(), (
            f"python/sphheat_core/_core/{name} is out of date: run pip install . && bash python/make_stubs.sh")
    # They ship with the package, with the PEP 561 marker.
    installed = Path(sh.__file__).parent
    assert (installed / "py.typed").exists() and (installed / "_core" / "__init__.pyi").exists()


GOOD_SCRIPT = """\
import numpy as np
import sphheat_core as sh

s: sh.Solver = sh.Solver.box(lower=(-1, -1, -1), upper=(1, 1, 1), dx=0.5)
s.set_material(rho=1.0, c=1.0, conductivity=np.ones(3))
s.set_flux(["x-", "x+"], q=1.0)
s.set_convection("z+", alpha=2.0, ambient=0.0)
s.temperature = np.zeros(s.n_particles)
s.advance(t_end=0.01, dt=1e-3)
t: float = s.time
n: int = s.n_particles + s.steps_taken
A, b = s.semi_discrete_operator()
r1, r2, at = sh.error_measures(s.temperature, sh.exact.case_n(s.positions, t))
k: int = at
names: list[str] = s.patch_names
"""

BAD_SCRIPT = """\
import sphheat_core as sh

s = sh.Solver.box(lower=(-1, -1, -1), upper=(1, 1, 1), dx=0.5)
s.advance(t_end="soon", dt=1e-3)
s.set_flux(3, q=1.0)
name: str = s.n_particles
s.no_such_method()
"""


def test_mypy_sees_the_signatures(tmp_path):
    """mypy on a script that uses the API passes, and on one that misuses it reports each misuse,
    so the stubs are read (an untyped module would let everything through)."""
    pytest.importorskip("mypy")
    (tmp_path / "good.py").write_text(GOOD_SCRIPT)
    (tmp_path / "bad.py").write_text(BAD_SCRIPT)
    r = subprocess.run([sys.executable, "-m", "mypy", "--no-error-summary", "--cache-dir", str(tmp_path / "cache"),
                        "--hide-error-context", "good.py", "bad.py"], cwd=tmp_path, capture_output=True, text=True)
    errors = [ln for ln in r.stdout.splitlines() if ": error:" in ln]
    assert not [e for e in errors if e.startswith("good.py")], r.stdout
    lines = sorted({int(e.split(":")[1]) for e in errors if e.startswith("bad.py")})
    assert lines == [4, 5, 6, 7], r.stdout + r.stderr


# ---------------------------------------------------------------------------------------------
# The case-file reference against the parser


def parser_keys() -> list[list[str]]:
    out = subprocess.run([SPHHEAT, "keys"], check=True, capture_output=True, text=True).stdout
    return [ln.split("\t") for ln in out.splitlines()]


@needs_cli
def test_case_file_table_is_the_parsers_key_list():
    """docs/guide/case-file.md holds exactly `sphheat keys --markdown`: every key, type, unit,
    default and meaning, in the parser's order."""
    table = subprocess.run([SPHHEAT, "keys", "--markdown"], check=True, capture_output=True, text=True).stdout
    page = (DOCS / "guide" / "case-file.md").read_text()
    rows = [ln for ln in page.splitlines() if ln.startswith("| `")]
    assert rows == [ln for ln in table.splitlines() if ln.startswith("| `")]
    assert table in page
    assert len(rows) == len(parser_keys()) >= 30


BOX_CASE = """\
[geometry]
type = "box"
lower = [-1.0, -1.0, -1.0]
upper = [1.0, 1.0, 1.0]
dx = 0.5
volumes = "trapezoid"

[method]
h_over_dx = 1.5
type_ii = "all"
scheme = "damped"
damping = 0.01

[material]
rho = 2.0
c = 3.0
conductivity = [1.0, 2.0, 3.0]

[initial]
temperature = 1.0

[source]
Q = 0.5

[[boundary]]
patches = ["x-", "x+"]
kind = "temperature"
value = 0.0

[[boundary]]
patches = "y-"
kind = "flux"
q = [[0.0, 0.0], [0.01, 1.0]]

[[boundary]]
patches = "z+"
kind = "convection"
alpha = 1.0
ambient = 0.0

[time]
t_end = 0.01
dt = 0.001

[output]
every = 5
times = [0.005]
probes = [[0.0, 0.0, 0.0]]
exact = "none"
fields = false
precision = "float32"
heat_rates = false
"""

CLOUD_CASE = """\
[geometry]
type = "particles"
particles = "cloud.csv"
boundary = "boundary.csv"

[method]
h = 0.75
support = "fixed"
order = "morton"

[time]
t_end = 0.01
dt = 0.001
"""


SHAPE_CASE = """\
[geometry]
type = "shape"
dx = 0.25
interior_depth = 0.5
csg = "plate - hole"

[geometry.parts.plate]
kind = "box"
lower = [-1.0, -1.0, -0.5]
upper = [1.0, 1.0, 0.5]

[geometry.parts.hole]
kind = "cylinder"
center = [0.0, 0.0, 0.0]
radius = 0.4
length = 2.0
axis = [0.0, 0.0, 1.0]
prefix = ""
names = { side = "bore" }

[time]
t_end = 0.01
dt = 0.001
integrator = "theta"
theta = 0.5
linear_solver = "direct"
tol = 1e-9
max_iterations = 500
"""

SPHERE_CASE = """\
[geometry]
type = "sphere"
dx = 0.25
center = [0.0, 0.0, 0.0]
radius = 1.0

[[boundary]]
patches = "surface"
kind = "convection"
alpha = 1.0
ambient = 0.0

[time]
t_end = 0.01
dt = 0.001
steady = true

[steady]
tol = 1e-9
linear_solver = "bicgstab"
max_iterations = 2000
"""

CYLINDER_CASE = """\
[geometry]
type = "cylinder"
dx = 0.25
radius = 0.5
length = 1.0
axis = [1.0, 0.0, 0.0]

[[boundary]]
patches = "side"
kind = "radiation"
emissivity = 0.5
ambient = 300.0

[time]
t_end = 0.01
dt = "auto"
rtol = 1e-3
atol = 1e-6
dt_initial = 0.001
dt_max = 0.005
"""

SURFACE_CASE = """\
[geometry]
type = "surface"
file = "cube.stl"
dx = 0.5
feature_angle = 30.0
scale = 1.0
weld_tolerance = 1e-7
bodies = "union"

[[boundary]]
patches = [{ near = [0.0, 0.0, 1.0] }, { normal = [0.0, 0.0, -1.0], tolerance = 10.0 }]
kind = "temperature"
value = 1.0

[[boundary]]
patches = "all"
kind = "flux"
q = 0.0

[time]
t_end = 0.01
dt = 0.001

[steady]
reference = 1.0
"""


def keys_of(text: str) -> set[str]:
    """The table.key names a case file sets ([[boundary]] entries as boundary.KEY, the parts of a
    shape as geometry.parts.NAME.KEY)."""
    out = set()
    for table, body in tomllib.loads(text).items():
        for entry in body if isinstance(body, list) else [body]:
            for k, v in entry.items():
                if table == "geometry" and k == "parts":
                    out.update(f"geometry.parts.NAME.{pk}" for part in v.values() for pk in part)
                elif table == "boundary" and k == "patches" and not isinstance(v, str):
                    out.add("boundary.patches")
                    out.update(f"boundary.patches.{pk}" for place in (v if isinstance(v, list) else [v])
                               if isinstance(place, dict) for pk in place)
                else:
                    out.add(f"{table}.{k}")
    return out


def check(case: Path) -> subprocess.CompletedProcess:
    return subprocess.run([SPHHEAT, "check", str(case)], capture_output=True, text=True)


@needs_cli
def test_parser_accepts_every_listed_key_and_no_other(tmp_path):
    """Case files that together set every listed key pass `sphheat check`; a key that is not
    listed is refused. (The parser also refuses to read a key the list lacks: std::logic_error.)"""
    listed = {row[0] for row in parser_keys()}
    cases = {"box": BOX_CASE, "cloud": CLOUD_CASE, "shape": SHAPE_CASE, "sphere": SPHERE_CASE, "cylinder": CYLINDER_CASE,
             "surface": SURFACE_CASE}
    assert set().union(*(keys_of(c) for c in cases.values())) == listed
    cubes.cube_stl(tmp_path / "cube.stl")
    for name in ("shape", "sphere", "cylinder", "surface"):
        case = tmp_path / f"{name}.toml"
        case.write_text(cases[name])
        r = check(case)
        assert r.returncode == 0, (name, r.stderr)
    box = tmp_path / "box.toml"
    box.write_text(BOX_CASE)
    r = check(box)
    assert r.returncode == 0, r.stderr
    s = sh.Solver.box(lower=(-1, -1, -1), upper=(1, 1, 1), dx=0.5)
    np.savetxt(tmp_path / "cloud.csv", np.column_stack([s.positions, s.volumes]), delimiter=",",
               header="x,y,z,volume", comments="")
    p, k, n = s.boundary_membership
    with open(tmp_path / "boundary.csv", "w") as f:
        f.write("particle,patch,nx,ny,nz\n")
        for i, patch, normal in zip(p, k, n):
            f.write(f"{i},{s.patch_names[patch]},{normal[0]},{normal[1]},{normal[2]}\n")
    cloud = tmp_path / "cloud.toml"
    cloud.write_text(CLOUD_CASE)
    r = check(cloud)
    assert r.returncode == 0, r.stderr
    assert "125 particles" in r.stdout
    unknown = tmp_path / "unknown.toml"
    unknown.write_text(BOX_CASE.replace("dx = 0.5", "dx = 0.5\nspacing = 0.5"))
    r = check(unknown)
    assert r.returncode != 0 and "unknown key 'geometry.spacing'" in r.stderr


@needs_cli
@pytest.mark.parametrize("page", ["README.md", "docs/getting-started.md", "docs/guide/case-file.md"])
def test_case_files_in_the_text_are_accepted(tmp_path, page):
    """Every TOML example in README and the manual passes `sphheat check`."""
    blocks = code_blocks(ROOT / page, "toml")
    assert blocks
    for k, text in enumerate(blocks):
        case = tmp_path / f"case{k}.toml"
        case.write_text(text)
        r = check(case)
        assert r.returncode == 0, f"{page}, TOML block {k}: {r.stderr}"


# ---------------------------------------------------------------------------------------------
# The link checker of the built manual


def test_link_checker_finds_broken_files_and_anchors(tmp_path):
    sys.path.insert(0, str(DOCS))
    try:
        from check_links import broken_links
    finally:
        sys.path.remove(str(DOCS))
    (tmp_path / "sub").mkdir()
    (tmp_path / "index.html").write_text(
        '<a href="sub/page.html#here">ok</a> <a href="#top">ok</a> <p id="top"></p>'
        '<a href="https://example.org/x">external</a> <img src="missing.png">'
        '<a href="sub/page.html#gone">bad anchor</a> <a href="nowhere.html">bad file</a>')
    (tmp_path / "sub" / "page.html").write_text('<h1 id="here">x</h1><a href="../index.html">up</a>')
    problems = broken_links(tmp_path)
    assert len(problems) == 3
    assert any("missing.png" in p for p in problems)
    assert any("#gone" in p for p in problems)
    assert any("nowhere.html" in p for p in problems)
