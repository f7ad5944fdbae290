#!/usr/bin/env bash
# Build llama-cpp-python once, with portable CPU flags, and print the wheel's path.
# The default native llama.cpp build uses AMX tile instructions that crash on some CPUs, so the
# embedded model's runtime is compiled with an explicit, portable instruction set. The source
# release is downloaded with the hash that locks/dev.lock pins and built without build isolation
# (its build back-end comes from the lock too). The wheel is tagged py3-none (ctypes bindings),
# so one build serves every Python; it is kept in a cache folder outside the checkout, keyed by
# version, source hash and flags, and copied into .wheels/ for the venvs that install it.
# llama.cpp's `common` library, which the bindings never load, is left out of the build
# (scripts/llama_no_common.cmake): that halves the compile.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-.venv/bin/python}
LOCK=${GAMELLM_LOCK:-locks/dev.lock}
FLAGS="-DGGML_NATIVE=OFF -DGGML_AVX=ON -DGGML_AVX2=ON -DGGML_FMA=ON -DGGML_F16C=ON -DGGML_BMI2=ON -DLLAVA_BUILD=OFF"
# shellcheck source=scripts/locked.sh
. scripts/locked.sh
ENTRY=$(lock_llama_entry "$LOCK")
[ -n "$ENTRY" ] || { echo "llama_wheel: no llama-cpp-python pin in $LOCK" >&2; exit 2; }
VERSION=$(printf '%s\n' "$ENTRY" | sed -n 's/^llama-cpp-python==\([^ ;\\]*\).*/\1/p')
NO_COMMON=$PWD/scripts/llama_no_common.cmake
KEY=$(printf '%s\n%s\n' "$ENTRY" "$FLAGS" | cat - "$NO_COMMON" | sha256sum | cut -c1-16)
CACHE=${GAMELLM_WHEEL_CACHE:-${XDG_CACHE_HOME:-$HOME/.cache}/gamellm/wheels}/llama-$VERSION-$KEY
WHEEL=$(ls "$CACHE"/llama_cpp_python-"$VERSION"-*.whl 2>/dev/null | head -n 1 || true)
if [ -z "$WHEEL" ]; then
  echo "building llama-cpp-python $VERSION (portable CPU flags, a few minutes)..." >&2
  WORK=$(mktemp -d)
  trap 'rm -rf "$WORK"' EXIT
  printf '%s\n' "$ENTRY" >"$WORK/llama.lock"
  "$PY" -m pip download --quiet --no-deps --no-build-isolation --no-binary :all: --require-hashes \
    -r "$WORK/llama.lock" -d "$WORK/src"
  # CMAKE_ARGS is split like a shell line: the path is quoted for a checkout with spaces
  CMAKE_ARGS="$FLAGS -DCMAKE_PROJECT_llama_cpp_INCLUDE=\"$NO_COMMON\"" \
    CMAKE_BUILD_PARALLEL_LEVEL=${CMAKE_BUILD_PARALLEL_LEVEL:-$(nproc)} \
    "$PY" -m pip wheel --quiet --no-cache-dir --no-deps --no-build-isolation \
    -w "$WORK/wheel" "$WORK"/src/*.tar.gz
  mkdir -p "$CACHE"
  mv "$WORK"/wheel/llama_cpp_python-*.whl "$CACHE"/
  WHEEL=$(ls "$CACHE"/llama_cpp_python-"$VERSION"-*.whl | head -n 1)
fi
mkdir -p .wheels
cp -p "$WHEEL" .wheels/
echo ".wheels/$(basename "$WHEEL")"
