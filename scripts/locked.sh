# Helpers for the hashed locks in locks/ (sourced by install.sh, llama_wheel.sh and
# check_package.sh). llama-cpp-python is locked by the hash of its source release and built
# here with portable flags, so installs take every other entry and that wheel separately.

# A lock without its llama-cpp-python entry, on stdout.
lock_without_llama() {
  awk '/^llama-cpp-python==/{skip=1; next} skip && /^[^ ]/{skip=0} !skip' "$1"
}

# A lock's llama-cpp-python entry (the pin and its hashes), on stdout.
lock_llama_entry() {
  awk '/^llama-cpp-python==/{on=1} on && /^ *#/{exit} on' "$1"
}

# The entries (pins and hashes) of the packages named after the lock, on stdout.
lock_entries() {
  local lock=$1
  shift
  awk -v names=" $* " 'BEGIN{IGNORECASE=1} /^[^ #]/{split($1, pin, "=="); on=index(names, " " pin[1] " ")>0}
    on && !/^ *#/' "$lock"
}

# The locked installer: .venv's uv (the lock pins it; it installs a lock in seconds where pip
# takes minutes), or nothing when it is missing or GAMELLM_INSTALLER=pip asks for pip. It is told
# to compile the bytecode, as pip does: without it every process compiles its imports again.
locked_uv() {
  [ "${GAMELLM_INSTALLER:-uv}" != pip ] && [ -x .venv/bin/uv ] && echo .venv/bin/uv
  return 0
}

# Install a lock, hash-checked and without resolving, into the venv of the python $1.
install_lock() {
  local python=$1 lock=$2 locked uv status=0
  locked=$(mktemp)
  lock_without_llama "$lock" >"$locked"
  uv=$(locked_uv)
  if [ -n "$uv" ]; then
    "$uv" pip install --quiet --require-hashes --no-deps --compile-bytecode --python "$python" \
      -r "$locked" || status=$?
  else
    "$python" -m pip install --quiet --disable-pip-version-check --require-hashes --no-deps \
      -r "$locked" || status=$?
  fi
  rm -f "$locked"
  return "$status"
}
