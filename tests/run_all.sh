#!/usr/bin/env bash
# Runs every test: builds the C++ library and unit tests (ctest), installs the Python package,
# runs pytest, then builds the manual with warnings as errors and checks its internal links. Does its own set-up on a fresh machine (see .ci/setup).
# Extra arguments go to pytest, e.g.  bash tests/run_all.sh -m slow   for the full-size paper runs.
set -euo pipefail
cd "$(dirname "$0")/.."
bash .ci/setup test

echo "== C++ unit tests (ctest)"
cmake -S . -B build/ctest -DCMAKE_BUILD_TYPE=Release -DSPHHEAT_BUILD_TESTS=ON -DSPHHEAT_BUILD_APP=ON >/dev/null
cmake --build build/ctest -j 2
ctest --test-dir build/ctest --output-on-failure -j 2

echo "== Python tests (pytest)"
python3 -m pytest "$@"

echo "== Manual (sphinx-build -W, examples gallery at small sizes, internal link check)"
bash docs/build.sh --no-install
