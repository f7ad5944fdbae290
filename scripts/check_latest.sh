#!/usr/bin/env bash
# Find drift on purpose: run the README's test command against the newest versions that
# pyproject.toml's ranges allow, not the lock. It clones the committed HEAD into a temporary
# folder, installs there with pip's resolver (eager upgrades), prints which packages differ from
# locks/dev.lock, then runs ruff, the import contracts, mypy and `pytest --slow` (extra pytest
# arguments pass through). Not part of CI: a failure here is news about tomorrow's fresh
# machine, to be fixed in the code, or by bounding a range, before the lock is refreshed.
set -euo pipefail
# a fresh venv sees only what is installed in it: not the caller's PYTHONPATH (a test process
# holding a Ray runtime exports one that names src/, and pip then takes gamellm as installed)
unset PYTHONPATH PYTHONHOME PYTHONSTARTUP
cd "$(dirname "$0")/.."
ROOT=$PWD
PY=${PYTHON:-python3}
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
git clone --quiet "$ROOT" "$WORK/repo"
# the layout tests read the shared TDW-MAT extract beside the checkout
[ -d "$ROOT/../shared" ] && ln -s "$ROOT/../shared" "$WORK/shared"
cd "$WORK/repo"
"$PY" -m venv .venv
.venv/bin/python -m pip install --quiet --upgrade pip setuptools wheel scikit-build-core
LLAMA=$(PYTHON=.venv/bin/python GAMELLM_LOCK="$ROOT/locks/dev.lock" bash scripts/llama_wheel.sh)
.venv/bin/python -m pip install --quiet --upgrade --upgrade-strategy eager "$LLAMA" \
  -e ".[test,gambit,studio,ray,anthropic]"
.venv/bin/python - "$ROOT/locks/dev.lock" <<'PY'
import re, sys
from importlib import metadata
locked = {}
for line in open(sys.argv[1]):
    m = re.match(r"^([A-Za-z0-9_.-]+)==([^ ;\\]+)", line)
    if m:
        locked.setdefault(m[1].lower().replace("_", "-"), set()).add(m[2])
newer = []
for dist in metadata.distributions():
    name = dist.metadata["Name"].lower().replace("_", "-")
    if name in locked and dist.version not in locked[name]:
        newer.append(f"{name} {'/'.join(sorted(locked[name]))} -> {dist.version}")
print(f"check_latest: {len(newer)} packages newer than the lock", file=sys.stderr)
for row in sorted(newer):
    print("  " + row, file=sys.stderr)
PY
export MPLBACKEND=Agg GAMELLM_UNLOCKED=1
.venv/bin/python -m ruff check . && .venv/bin/lint-imports && .venv/bin/mypy &&
  .venv/bin/python -m pytest --slow "$@"
