#!/usr/bin/env bash
# Installs everything the project needs on a fresh Debian machine; quick when all is present.
#   - Debian packages (apt-get, only what is missing): the C++ toolchain, Eigen, GoogleTest,
#     clang-format; Debian's Blender 3.4 with the system Python's numpy and pytest; Xvfb, Mesa and
#     xdotool for the checks that need Blender's window
#   - .venv with the pinned PyPI packages of requirements.txt
#   - .venv-bpy with the bpy module from PyPI (Blender 5.0) and requirements-bpy.txt
# A venv is re-installed when its requirements file changes.
set -euo pipefail
cd "$(dirname "$0")/.."

APT_PACKAGES=(g++ cmake make libeigen3-dev libgtest-dev clang-format
              blender python3-numpy python3-pytest xvfb xauth libgl1-mesa-dri xdotool
              assimp-testmodels)
missing=()
for p in "${APT_PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing Debian packages: ${missing[*]}"
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${missing[@]}" >/dev/null
fi

PYTHON="${PYTHON:-python3}"
venv() {  # venv DIR REQUIREMENTS
  local dir=$1 req=$2
  if [ ! -x "$dir/bin/python" ]; then
    echo "setup: creating $dir with $($PYTHON --version)"
    "$PYTHON" -m venv "$dir"
  fi
  if [ ! -f "$dir/.requirements.stamp" ] || ! cmp -s "$req" "$dir/.requirements.stamp"; then
    echo "setup: installing the pinned packages of $req into $dir"
    if ! "$dir/bin/python" -m pip install -q --disable-pip-version-check -r "$req"; then
      echo "setup: could not install $req into $dir (see pip's message above)" >&2
      exit 1
    fi
    cp "$req" "$dir/.requirements.stamp"
  fi
}
venv .venv requirements.txt
venv .venv-bpy requirements-bpy.txt
