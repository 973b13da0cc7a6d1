#!/usr/bin/env bash
# Installs everything the project needs on a fresh Debian machine; quick when all is present.
#   - Debian packages (apt-get, only what is missing): the C++ toolchain, Eigen, GoogleTest,
#     clang-format; Debian's Blender 3.4 with the system Python's numpy and pytest; Xvfb, Mesa and
#     xdotool for the checks that need Blender's window
#   - .venv (Python 3.11) with the pinned PyPI packages of requirements.txt
#   - one venv per Blender the tests run in, with the bpy module from PyPI: .venv-bpy45 (4.5 LTS,
#     Python 3.11), .venv-bpy50 (5.0, Python 3.11) and .venv-bpy53 (5.3, Python 3.13)
#   - .venv-py310 (Python 3.10, the official Blender 3.4-4.0 builds' Python) for tests/python
# The module is built for each Python a supported Blender embeds (3.10, 3.11, 3.13): the Pythons
# come from scripts/pythons.sh (PYTHON310 / PYTHON311 / PYTHON313 override); a missing one is
# reported and the others are set up. A venv is made afresh when its requirements file changes.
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

venv() {  # venv DIR REQUIREMENTS PYTHON
  local dir=$1 req=$2 python=$3
  if [ -x "$dir/bin/python" ] && ! "$dir/bin/python" -c "" 2>/dev/null; then
    rm -rf "$dir"  # its interpreter is gone
  fi
  if [ ! -x "$dir/bin/python" ]; then
    echo "setup: creating $dir with $("$python" --version)"
    "$python" -m venv "$dir"
  fi
  if [ -f "$dir/.requirements.stamp" ] && ! cmp -s "$req" "$dir/.requirements.stamp"; then
    echo "setup: $req changed: $dir made afresh (a package left out is gone from it too)"
    rm -rf "$dir"
    "$python" -m venv "$dir"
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
# Python 3.11 serves the development venv, Debian's Blender 3.4 (system Python 3.11) and bpy 4.5 / 5.0.
PY311=$(bash scripts/pythons.sh 3.11 || true)
PY311=${PY311:-python3}
venv .venv requirements.txt "$PY311"
venv .venv-bpy45 requirements-bpy45.txt "$PY311"
if [ -d .venv-bpy ] && [ ! -d .venv-bpy50 ]; then
  mv .venv-bpy .venv-bpy50  # the bpy 5.0 venv before it was named for its version
fi
venv .venv-bpy50 requirements-bpy50.txt "$PY311"

if PY310=$(bash scripts/pythons.sh 3.10); then
  venv .venv-py310 requirements-py310.txt "$PY310"
else
  echo "setup: no Python 3.10 on this machine (set PYTHON310=/path/to/python3.10): the module for" \
    "the official Blender 3.4-4.0 builds is not built and tests/python does not run under 3.10" >&2
fi
if PY313=$(bash scripts/pythons.sh 3.13); then
  venv .venv-bpy53 requirements-bpy53.txt "$PY313"
else
  echo "setup: no Python 3.13 on this machine (set PYTHON313=/path/to/python3.13): the module for" \
    "Blender 5.1 and newer is not built and the tests in bpy 5.3 do not run" >&2
fi
