#!/usr/bin/env bash
# Regenerates the type stubs of the compiled module from the installed package:
# python/sphheat_core/_core/__init__.pyi and exact.pyi (pybind11-stubgen, docs extra).
# Run after changing python/bindings.cpp and reinstalling (pip install .); tests/python/test_docs.py
# fails while the committed stubs differ from what this writes.
set -euo pipefail
cd "$(dirname "$0")"
out="$(mktemp -d)"
# From another folder, so that the installed package is imported, not python/sphheat_core.
(cd "$out" && python3 -m pybind11_stubgen sphheat_core._core -o "$out" --numpy-array-wrap-with-annotated --exit-code)
rm -rf sphheat_core/_core
cp -r "$out/sphheat_core/_core" sphheat_core/_core
rm -rf "$out"
echo "stubs: wrote python/sphheat_core/_core/"
