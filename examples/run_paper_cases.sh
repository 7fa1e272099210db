#!/usr/bin/env bash
# The main job: the paper's two cases at the paper's resolution through `sphheat run`
# (examples/cases/paper_r.toml, paper_n.toml), their error tables and probe values, and the
# paper's figures (probes, top-face contours, errors) as PNGs in results/paper_r, results/paper_n.
# Does its own set-up on a fresh machine (see .ci/setup).
set -euo pipefail
cd "$(dirname "$0")/.."
bash .ci/setup plot
for case in paper_r paper_n; do
  echo "== sphheat run examples/cases/${case}.toml"
  sphheat run "examples/cases/${case}.toml" --out "results/${case}"
  python3 examples/print_errors.py "results/${case}"
done
python3 examples/paper_figures.py results/paper_r results/paper_n
