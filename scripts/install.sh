#!/usr/bin/env bash
# Create .venv and install gamellm in editable mode with every test dependency, exactly as
# locked: locks/dev.lock pins the runtime, the extras test, gambit, studio, ray, anthropic and jit,
# and the build and lock tools, each with its hashes (scripts/lock.sh refreshes it). Nothing is
# resolved here and nothing unlocked is downloaded: gamellm and llama-cpp-python are built
# without build isolation, from the locked back-ends. llama-cpp-python comes from the portable
# wheel that scripts/llama_wheel.sh builds once per machine.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-python3}
LOCK=locks/dev.lock
[ -x .venv/bin/python ] || "$PY" -m venv .venv
VPY=.venv/bin/python
# shellcheck source=scripts/locked.sh
. scripts/locked.sh
LOGS=$(mktemp -d)
BUILD=
trap '[ -z "$BUILD" ] || kill "$BUILD" 2>/dev/null || true; rm -rf "$LOGS"' EXIT
# llama-cpp-python compiles (minutes of CPU) while the lock's packages download and unpack
# (mostly I/O): its build back-end is installed first, with uv (which then installs the lock),
# and the build starts in the background. pip is brought to its locked version here too: the
# build runs pip, and the lock's install must not replace it under the running build.
BUILD_TOOLS=$(mktemp -p "$LOGS")
lock_entries "$LOCK" pip scikit-build-core packaging pathspec uv >"$BUILD_TOOLS"
"$VPY" -m pip install --quiet --disable-pip-version-check --require-hashes --no-deps \
  -r "$BUILD_TOOLS"
PYTHON="$VPY" bash scripts/llama_wheel.sh >"$LOGS/wheel" 2>"$LOGS/wheel.err" &
BUILD=$!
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
install_lock "$VPY" "$LOCK"
if ! wait "$BUILD"; then
  cat "$LOGS/wheel.err" >&2
  echo "install: building llama-cpp-python failed (above)" >&2
  exit 1
fi
cat "$LOGS/wheel.err" >&2
WHEEL=$(cat "$LOGS/wheel")
"$VPY" -m pip install --quiet --no-deps --force-reinstall "$WHEEL"
"$VPY" -m pip install --quiet --no-deps --no-build-isolation -e .
# the lock is complete: every requirement of every installed package is met
"$VPY" -m pip check >/dev/null || { "$VPY" -m pip check >&2; exit 1; }
