#!/usr/bin/env bash
# Create .venv and install gamellm in editable mode with its test extras; llama-cpp-python comes
# from the portable wheel that scripts/llama_wheel.sh builds once into .wheels/.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-python3}
[ -x .venv/bin/python ] || "$PY" -m venv .venv
.venv/bin/python -m pip install --quiet --upgrade pip
PYTHON=.venv/bin/python bash scripts/llama_wheel.sh
.venv/bin/python -m pip install --quiet --find-links .wheels -e ".[${GAMELLM_EXTRAS:-test,gambit}]"
