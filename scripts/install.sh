#!/usr/bin/env bash
# Create .venv and install gamellm in editable mode with its test extras (the studio's and Ray's
# too, so that the studio and sweep tests run); llama-cpp-python comes from the portable wheel
# that scripts/llama_wheel.sh builds once into .wheels/.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-python3}
[ -x .venv/bin/python ] || "$PY" -m venv .venv
.venv/bin/python -m pip install --quiet --upgrade pip
# The studio's browser tests drive Debian's Chromium through its chromedriver (no browser is
# downloaded); as root on Debian they are installed here, elsewhere those tests are skipped.
if ! command -v chromium >/dev/null || ! command -v chromedriver >/dev/null; then
  if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
    { apt-get update -qq && apt-get install -y -qq chromium chromium-driver >/dev/null; } ||
      echo "note: chromium could not be installed; the browser tests will skip" >&2
  else
    echo "note: chromium and chromium-driver are not installed; the browser tests will skip" >&2
  fi
fi
PYTHON=.venv/bin/python bash scripts/llama_wheel.sh
.venv/bin/python -m pip install --quiet --find-links .wheels -e ".[${GAMELLM_EXTRAS:-test,gambit,studio,ray}]"
