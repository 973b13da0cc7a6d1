#!/usr/bin/env bash
# Prints the path of a Python interpreter of the given version (3.10, 3.11, 3.13), or nothing and
# exit status 1 when this machine has none.
#
#   scripts/pythons.sh 3.13
#
# The environment variable PYTHON310 / PYTHON311 / PYTHON313 (the version without its dot) names
# the interpreter to use; otherwise the first one that runs and reports that version among:
# python3.X on PATH, pyenv's versions (~/.pyenv or $PYENV_ROOT), /usr/bin and /usr/local/bin.
set -uo pipefail
version=${1:?usage: scripts/pythons.sh 3.X}
var="PYTHON${version/./}"

is_version() {  # is_version PATH: the interpreter runs and is Python $version
  [ -n "$1" ] && [ -x "$1" ] || command -v "$1" >/dev/null 2>&1 || return 1
  local got
  got=$("$1" -c 'import sys; print("%d.%d" % sys.version_info[:2])' 2>/dev/null) || return 1
  [ "$got" = "$version" ]
}

if [ -n "${!var:-}" ]; then
  if is_version "${!var}"; then
    command -v "${!var}"
    exit 0
  fi
  echo "pythons.sh: $var=${!var} is not a Python $version interpreter" >&2
  exit 1
fi

candidates=()
if on_path=$(command -v "python$version" 2>/dev/null); then candidates+=("$on_path"); fi
root=${PYENV_ROOT:-$HOME/.pyenv}
for dir in "$root"/versions/"$version".*; do
  [ -d "$dir" ] && candidates+=("$dir/bin/python$version")
done
candidates+=("/usr/bin/python$version" "/usr/local/bin/python$version")
for c in "${candidates[@]}"; do
  if is_version "$c"; then
    # A pyenv shim only runs when that version is selected: print the real interpreter.
    "$c" -c 'import sys; print(sys.executable)'
    exit 0
  fi
done
exit 1
