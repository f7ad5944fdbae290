#!/usr/bin/env bash
# Build the documentation site into OUT (default docs/_build): the doctests, then the HTML.
# Warnings are errors: a broken cross-reference, a command or file format without its reference
# page, a failing example or an example command with an unexpected exit status fails the build.
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${1:-docs/_build}
export MPLBACKEND=Agg
.venv/bin/sphinx-build -E -n -W --keep-going -q -b doctest docs "$OUT/doctest"
.venv/bin/sphinx-build -E -n -W --keep-going -q -b html docs "$OUT/html"
echo "docs: $OUT/html/index.html" >&2
