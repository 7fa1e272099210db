#!/usr/bin/env bash
# Builds the manual into docs/_build/html (open docs/_build/html/index.html).
# Usage: bash docs/build.sh            installs the package with its docs extras, then builds
#        bash docs/build.sh --no-install   builds only (the package and the extras already installed)
# Warnings are errors (-W); the examples gallery runs every example at a small size.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ "${1:-}" != "--no-install" ]; then
  python3 -m pip install -q --disable-pip-version-check ".[docs]"
fi
rm -rf docs/_build/html docs/gallery
python3 -m sphinx -W --keep-going -q -b html docs docs/_build/html
echo "docs: built docs/_build/html/index.html"
python3 docs/check_links.py docs/_build/html
