#!/usr/bin/env bash
# Create .venv and install gamellm with its test extras (and Ray, for the sweep tests on a real
# local runtime), building llama-cpp-python portably.
# The default native llama.cpp build uses AMX tile instructions that crash on some CPUs, so the
# embedded model's runtime is compiled with an explicit, portable instruction set.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-python3}
LLAMA_VERSION=0.3.36
[ -x .venv/bin/python ] || "$PY" -m venv .venv
.venv/bin/python -m pip install --quiet --upgrade pip
if ! .venv/bin/python -c "import llama_cpp, sys; sys.exit(llama_cpp.__version__ != '$LLAMA_VERSION')" 2>/dev/null; then
  echo "building llama-cpp-python $LLAMA_VERSION (portable CPU flags, a few minutes)..." >&2
  CMAKE_ARGS="-DGGML_NATIVE=OFF -DGGML_AVX=ON -DGGML_AVX2=ON -DGGML_FMA=ON -DGGML_F16C=ON -DGGML_BMI2=ON -DLLAVA_BUILD=OFF" \
    .venv/bin/python -m pip install --quiet --no-cache-dir "llama-cpp-python[server]==$LLAMA_VERSION"
fi
.venv/bin/python -m pip install --quiet -e ".[${GAMELLM_EXTRAS:-test,gambit,ray}]"
