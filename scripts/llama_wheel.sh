#!/usr/bin/env bash
# Build llama-cpp-python once into .wheels/ with portable CPU flags (no-op when it is there).
# The default native llama.cpp build uses AMX tile instructions that crash on some CPUs, so the
# embedded model's runtime is compiled with an explicit, portable instruction set. Every venv
# (the development one, the packaging check's) then installs this wheel with --find-links.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-python3}
LLAMA_VERSION=0.3.36
# the wheel is for one interpreter: look for this one's tag (cp311 for CPython 3.11)
TAG=$("$PY" -c 'import sys; print(f"cp{sys.version_info[0]}{sys.version_info[1]}")')
if ! ls .wheels/llama_cpp_python-"$LLAMA_VERSION"-"$TAG"-*.whl >/dev/null 2>&1; then
  echo "building llama-cpp-python $LLAMA_VERSION (portable CPU flags, a few minutes)..." >&2
  CMAKE_ARGS="-DGGML_NATIVE=OFF -DGGML_AVX=ON -DGGML_AVX2=ON -DGGML_FMA=ON -DGGML_F16C=ON -DGGML_BMI2=ON -DLLAVA_BUILD=OFF" \
    "$PY" -m pip wheel --quiet --no-cache-dir --no-deps -w .wheels "llama-cpp-python==$LLAMA_VERSION"
fi
