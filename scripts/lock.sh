#!/usr/bin/env bash
# Refresh the locks: every package pinned exactly with its hashes, for every Python >= 3.11 and
# platform (a universal resolution).
# - locks/dev.lock: the runtime, the extras test, gambit, studio, ray, anthropic and jit, and the
#   tools of locks/tools.in; scripts/install.sh (and so CI) installs exactly this.
# - locks/runtime.lock: what `pip install gamellm[studio]` needs, inside dev.lock's pins; the
#   package check (scripts/check_package.sh) installs the built wheel over exactly this.
# - locks/bench.lock: the benchmark peers (the bench extra), resolved inside dev.lock's pins.
# Extra uv arguments pass through: `--upgrade-package numpy`, or `--upgrade` for everything.
set -euo pipefail
cd "$(dirname "$0")/.."
UV=${UV:-.venv/bin/uv}
[ -x "$UV" ] || { echo "lock: $UV not found; run scripts/install.sh first (the lock installs uv)" >&2; exit 2; }
compile() { "$UV" pip compile --universal --python-version 3.11 --generate-hashes --no-header --quiet "$@"; }
compile pyproject.toml locks/tools.in --extra test --extra gambit --extra studio --extra ray \
  --extra anthropic --extra jit --output-file locks/dev.lock "$@"
compile pyproject.toml --extra studio --constraints locks/dev.lock --output-file locks/runtime.lock "$@"
compile pyproject.toml --extra bench --constraints locks/dev.lock --output-file locks/bench.lock "$@"
for lock in locks/dev.lock locks/runtime.lock locks/bench.lock; do
  echo "lock: $lock has $(grep -c '^[a-z0-9].*==' "$lock") pins" >&2
done
