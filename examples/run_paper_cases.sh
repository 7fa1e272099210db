#!/usr/bin/env bash
# The main job: the paper's two cases at the paper's resolution, with error tables, probe values
# and plots (results/). Does its own set-up on a fresh machine (see .ci/setup).
set -euo pipefail
cd "$(dirname "$0")/.."
bash .ci/setup plot
python3 examples/paper_cases.py --out results "$@"
