#!/usr/bin/env bash
# Build the documentation site into OUT (default docs/_build): the HTML, then the doctests.
# Warnings are errors: a broken cross-reference, a command or file format without its reference
# page, a failing example or an example command with an unexpected exit status fails the build.
# Sphinx reads a copy of docs/ (autosummary writes its API pages beside the sources) beside
# links to the rest of the checkout (pages include files from src/, tests/ and examples/), so
# the checkout is left as it was found. The two builders share one environment (OUT/doctrees):
# the sources are read, and the example commands run, once.
set -euo pipefail
# the pages' commands see only what a reader's shell would: no plug-in tasks or concepts, model
# or module path of the caller (a test process may have exported some for its own runs)
unset GAMELLM_TASKS GAMELLM_CONCEPTS GAMELLM_MODEL PYTHONPATH
cd "$(dirname "$0")/.."
OUT=$(mkdir -p "${1:-docs/_build}" && cd "${1:-docs/_build}" && pwd)
TREE=$(mktemp -d)
trap 'rm -rf "$TREE"' EXIT
for entry in * .[!.]*; do
  case "$entry" in docs | .git | .venv) ;; *) ln -s "$PWD/$entry" "$TREE/$entry" ;; esac
done
mkdir "$TREE/docs"
tar -C docs --exclude=./_build --exclude=./reference/generated -cf - . | tar -C "$TREE/docs" -xf -
export MPLBACKEND=Agg GAMELLM_REPO_ROOT=$PWD
# -j: the pages are read (and their example commands run) by one process per core
.venv/bin/sphinx-build -E -n -W --keep-going -q -j "${GAMELLM_DOCS_JOBS:-auto}" -d "$OUT/doctrees" -b html "$TREE/docs" "$OUT/html"
.venv/bin/sphinx-build -n -W --keep-going -q -d "$OUT/doctrees" -b doctest "$TREE/docs" "$OUT/doctest"
echo "docs: $OUT/html/index.html" >&2
