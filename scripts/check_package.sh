#!/usr/bin/env bash
# Build the sdist and, from it, the wheel; install the wheel into a fresh venv over the locked
# runtime (locks/runtime.lock, hash-checked) and the portable llama-cpp-python wheel built
# earlier, check that the lock meets every requirement the wheel declares, and run one smoke
# command per sub-command from outside the source tree, so that a file missing from the package
# (prompts, templates, scenarios, layouts, the studio's files) fails here and not for a user.
# Everything it makes lives in a temporary folder: the checkout is left as it was found.
set -euo pipefail
# a fresh venv sees only what is installed in it: not the caller's PYTHONPATH (a test process
# holding a Ray runtime exports one that names src/, and pip then takes gamellm as installed)
unset PYTHONPATH PYTHONHOME PYTHONSTARTUP GAMELLM_TASKS GAMELLM_CONCEPTS GAMELLM_MODEL
cd "$(dirname "$0")/.."
ROOT=$PWD
PY=${PYTHON:-python3}
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
LLAMA=$(bash scripts/llama_wheel.sh)
# shellcheck source=scripts/locked.sh
. scripts/locked.sh
.venv/bin/python -m build --no-isolation --outdir "$WORK/dist" . >"$WORK/build.log" 2>&1 ||
  { cat "$WORK/build.log" >&2; exit 1; }
# the locked installer (uv) makes the venv and installs into it, pip where uv is not installed
UV=$(locked_uv)
VENV_PY="$WORK/venv/bin/python"
if [ -n "$UV" ]; then "$UV" venv --quiet --python "$PY" "$WORK/venv"; else "$PY" -m venv "$WORK/venv"; fi
install_lock "$VENV_PY" locks/runtime.lock
WHEEL=$(ls "$WORK"/dist/gamellm-*.whl)
if [ -n "$UV" ]; then
  "$UV" pip install --quiet --no-deps --python "$VENV_PY" "$ROOT/$LLAMA" "$WHEEL"
  "$UV" pip check --quiet --python "$VENV_PY" >&2
else
  "$VENV_PY" -m pip install --quiet --no-deps "$ROOT/$LLAMA" "$WHEEL"
  "$VENV_PY" -m pip check >&2
fi
# every file of the source package (prompts, templates, scenarios, layouts, the studio's page)
# is in the installed one
(cd "$ROOT" && git ls-files src/gamellm) >"$WORK/tracked.txt"
"$VENV_PY" - "$WORK/tracked.txt" <<'PY'
import pathlib, sys
import gamellm
installed = pathlib.Path(gamellm.__file__).parent
tracked = [line.strip() for line in open(sys.argv[1]) if line.strip()]
missing = [p for p in tracked if not (installed / p.removeprefix("src/gamellm/")).exists()]
if missing:
    sys.exit("missing from the wheel: " + ", ".join(missing))
print(f"package check: all {len(tracked)} files of src/gamellm are in the wheel", file=sys.stderr)
PY
cd "$WORK"
G="$WORK/venv/bin/gamellm"
export MPLBACKEND=Agg GAMELLM_CACHE_DIR="$WORK/cache"
run() { echo "+ gamellm $*" >&2; "$G" "$@" >"$WORK/last.out" 2>"$WORK/last.err" || {
  cat "$WORK/last.out" "$WORK/last.err" >&2; echo "package check failed: gamellm $*" >&2; exit 1; }; }
cat >game.json <<'JSON'
{"players": ["Row", "Col"], "actions": [["Up", "Down"], ["Left", "Right"]],
 "payoffs": {"Row": [[3, 0], [5, 1]], "Col": [[3, 5], [0, 1]]}}
JSON
# Most sub-commands run one after another in one interpreter of the installed package (a process
# each would spend most of its time starting Python and importing gamellm): what they read from
# the package is the same. The console script itself runs for --version, the embedded model,
# the sweep (its worker processes) and the studio.
cat >in-process.txt <<'CMDS'
solve game.json --write game.nfg --json
solve game.nfg --all --json
llm check --model null:first --json
drive highway --json
tune tune_no_overtake --tuner baseline --feedback auto --rounds 1 --out tune-run --json
tune tune_no_overtake --feedback auto --rounds 1 --model null:random --out tune-llm --json
poacher --planner heuristic --episodes 4 --json
transport --planner heuristic --episodes 2 --plot --out transport-run --json
transport --planner direct-llm --model null:random --generated 1 --max-decisions 2 --json
schema --out schemas
CMDS
"$VENV_PY" - in-process.txt <<'PY' || exit 1
import contextlib, io, shlex, sys
from gamellm.cli import main
for line in open(sys.argv[1], encoding="utf-8"):
    argv = shlex.split(line)
    print("+ gamellm " + " ".join(argv), file=sys.stderr)
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = main(argv)
        except SystemExit as stop:
            code = stop.code if isinstance(stop.code, int) else 1
    if code:
        sys.stderr.write(out.getvalue() + err.getvalue())
        sys.exit(f"package check failed: gamellm {' '.join(argv)}")
PY
run --version
run llm check --model local --json
run poacher --planner game-llm --model local --episodes 1 --max-decisions 1 --json
cat >sweep.yaml <<'YAML'
episodes: 3
seed: 200000
grid: {tasks: [poacher, transport], planners: [heuristic, game-llm], models: blind}
models: {blind: {spec: "null:random"}}
tasks: {transport: {episodes: 1, max_decisions: 2}}
YAML
run sweep sweep.yaml --dry-run
run sweep sweep.yaml --out sweep-run --json
# the studio: serve its page and its static files from the installed package, then stop it
PORT=$("$VENV_PY" -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
echo "+ gamellm studio --port $PORT" >&2
"$G" studio --port "$PORT" --runs transport-run >"$WORK/studio.log" 2>&1 &
STUDIO=$!
"$VENV_PY" - "$PORT" <<'PY' || { cat "$WORK/studio.log" >&2; kill "$STUDIO"; exit 1; }
import re, sys, time, urllib.request
base = f"http://127.0.0.1:{sys.argv[1]}"
for _ in range(120):
    try:
        page = urllib.request.urlopen(base + "/", timeout=2).read().decode()
        break
    except OSError:
        time.sleep(0.5)
else:
    sys.exit("the studio did not answer")
assets = re.findall(r'(?:src|href)="(/static/[^"]+)"', page)
assert assets, "the page names no static files"
for path in assets:
    urllib.request.urlopen(base + path, timeout=5).read()
urllib.request.urlopen(base + "/api/config", timeout=5).read()
urllib.request.urlopen(base + "/api/runs", timeout=5).read()
PY
kill -INT "$STUDIO"; wait "$STUDIO" || true
echo "package check: sdist and wheel built ($(ls "$WORK"/dist | wc -l) files); every smoke command passed" >&2
