"""The user pages' examples run as they stand: the Python blocks of docs/your-own-part.md in
order in one namespace (in a folder holding the heat sink's STL), printing what the page says they
print, and the page's case file passes `sphheat check`. A block whose first line is
``# needs: NAME`` runs once the module has NAME (names of the next release) and is skipped until
then; the test lists which it skipped."""

import re
import shutil
import subprocess
from pathlib import Path

import pytest

import sphheat_core as sh

ROOT = Path(__file__).resolve().parents[2]
PAGE = ROOT / "docs" / "your-own-part.md"
SPHHEAT = shutil.which("sphheat")


def blocks(lang: str) -> list[str]:
    return re.findall(rf"^```{lang}\n(.*?)^```$", PAGE.read_text(), flags=re.M | re.S)


def available(block: str) -> bool:
    """False when the block's '# needs:' names something the installed module lacks."""
    m = re.match(r"# needs: (.*)\n", block)
    if not m:
        return True
    for name in re.split(r"[ ,]+", m.group(1).strip()):
        owner, attr = (sh.Solver, name[2:]) if name.startswith("s.") else (sh, name.removeprefix("sh."))
        if not hasattr(owner, attr):
            return False
    return True


@pytest.mark.filterwarnings("ignore::DeprecationWarning")
def test_your_own_part_runs_and_prints_what_it_says(tmp_path, monkeypatch, capsys):
    shutil.copyfile(ROOT / "examples" / "heat_sink" / "heat_sink.stl", tmp_path / "heat_sink.stl")
    monkeypatch.chdir(tmp_path)
    namespace: dict = {}
    skipped = []
    for k, block in enumerate(blocks("python")):
        if not available(block):
            skipped.append(block.splitlines()[0])
            continue
        exec(compile(block, f"your-own-part.md, Python block {k}", "exec"), namespace)
    out = capsys.readouterr().out
    text = PAGE.read_text()
    # What the page says the blocks print (measured; the steady figures are the solve's own answer).
    for said in ("16926 particles, 26 patches", "volume 1.2e-05 m^3 against 1.2e-05; smallest\nspacing 1.00 dx",
                 "steady: T from 51.2 to 56.1 °C, mean 54.0 °C"):
        assert said in text
        assert said.replace("\n", " ") in out
    assert (tmp_path / "heat_sink_T.vtu").exists()
    print("skipped until the module has them:", skipped)


@pytest.mark.skipif(SPHHEAT is None, reason="the sphheat executable is not on PATH (pip install .)")
def test_your_own_part_case_file_is_accepted(tmp_path):
    (case,) = blocks("toml")
    shutil.copyfile(ROOT / "examples" / "heat_sink" / "heat_sink.stl", tmp_path / "heat_sink.stl")
    (tmp_path / "heat_sink.toml").write_text(case)
    r = subprocess.run([SPHHEAT, "check", "heat_sink.toml"], cwd=tmp_path, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    # The page quotes check's output; the lines it quotes are the ones check prints.
    quoted = re.search(r"```\n(heat_sink\.toml: .*?)```", PAGE.read_text(), flags=re.S).group(1)
    for line in quoted.splitlines():
        if line != "..." and not line.endswith("..."):
            assert line in r.stdout.splitlines(), line
