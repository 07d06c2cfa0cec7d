#!/usr/bin/env bash
# The one set-up path (the Makefile and the Dockerfile both call it): system libraries, a virtual
# environment with Python >= 3.12, and the package installed editable with its dev tools.
#   VENV=DIR     where the virtual environment goes (default .venv)
#   EXTRAS=LIST  pip extras to install (default dev)
#   CONSTRAINTS=FILE  pip constraints (default constraints.txt, the measured versions; empty: none)
#   OPTIONAL_APT="PKG ..."  system packages installed when root, else only reported (make test: chromium,
#                which the browser test uses to screenshot Meshcat pages)
set -euo pipefail
cd "$(dirname "$0")/.."
VENV="${VENV:-.venv}"
EXTRAS="${EXTRAS:-dev}"
# The shared libraries the wheels load that a minimal Debian lacks (measured with ldd over pydrake,
# open3d, coacd and manifold3d): open3d needs libusb, libGL, libEGL and libX11; Drake's libdrake.so
# needs GLib. Each entry lists a package's names, newest release's first (Debian 13 renamed GLib's
# to libglib2.0-0t64); the first one installed, or else the first apt knows, is used.
APT_PACKAGES=(libusb-1.0-0 "libglib2.0-0t64|libglib2.0-0" libgl1 libegl1 libx11-6)

# --- system libraries (Debian / Ubuntu) ---------------------------------------------------------
installed() { dpkg-query -W -f='${Status}' "$1" 2>/dev/null | grep -q "install ok installed"; }
missing=()
if command -v dpkg-query >/dev/null 2>&1; then
  for entry in "${APT_PACKAGES[@]}"; do
    IFS='|' read -r -a names <<< "$entry"
    have=""
    for n in "${names[@]}"; do installed "$n" && have="$n" && break; done
    [ -n "$have" ] || missing+=("$entry")
  done
fi
if [ ${#missing[@]} -gt 0 ]; then
  if [ "$(id -u)" -eq 0 ] && command -v apt-get >/dev/null 2>&1; then
    apt-get update -qq
    chosen=()
    for entry in "${missing[@]}"; do
      IFS='|' read -r -a names <<< "$entry"
      pick="${names[-1]}"
      for n in "${names[@]}"; do
        if apt-cache show "$n" >/dev/null 2>&1; then pick="$n"; break; fi
      done
      chosen+=("$pick")
    done
    missing=("${chosen[@]}")
    echo "setup: installing system packages: ${missing[*]}"
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
  else
    echo "setup: these system packages are missing; install them first (one name of each a|b):" >&2
    echo "  sudo apt-get install -y ${missing[*]//|/ or }" >&2
    exit 1
  fi
fi

# Optional system packages: installed when we can, otherwise their tests say why they skipped.
optional=()
for p in ${OPTIONAL_APT:-}; do
  command -v dpkg-query >/dev/null 2>&1 || break
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || optional+=("$p")
done
if [ ${#optional[@]} -gt 0 ]; then
  if [ "$(id -u)" -eq 0 ] && command -v apt-get >/dev/null 2>&1; then
    echo "setup: installing optional system packages: ${optional[*]}"
    { apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
        "${optional[@]}" >/dev/null; } || echo "setup: could not install ${optional[*]}; the tests that need them skip"
  else
    echo "setup: optional system packages missing (not root): ${optional[*]}; the tests that need them skip"
  fi
fi

# --- Python >= 3.12 ------------------------------------------------------------------------------
find_python() {
  local c
  for c in "${PYTHON:-}" python3.12 python3.13 python3 \
           "$HOME"/.pyenv/versions/3.12*/bin/python "$HOME"/.pyenv/versions/3.13*/bin/python; do
    [ -n "$c" ] || continue
    command -v "$c" >/dev/null 2>&1 || [ -x "$c" ] || continue
    if "$c" -c 'import sys; sys.exit(0 if sys.version_info >= (3, 12) else 1)' 2>/dev/null; then
      echo "$c"; return 0
    fi
  done
  return 1
}

if [ ! -x "$VENV/bin/python" ]; then
  py=$(find_python) || { echo "setup: no Python >= 3.12 found (tried python3.12, python3.13, pyenv); set PYTHON=..." >&2; exit 1; }
  echo "setup: creating $VENV with $py ($("$py" --version))"
  "$py" -m venv "$VENV"
fi

# --- the package ---------------------------------------------------------------------------------
# Within the versions in constraints.txt (the ones the README's figures were measured with: the same
# planning code lifted 46/63 or 40/63 of experiment 1's novel trials on two days' resolutions of the
# unpinned dependencies); CONSTRAINTS= resolves afresh, CONSTRAINTS=FILE uses another list.
CONSTRAINTS="${CONSTRAINTS-constraints.txt}"
pins=()
if [ -n "$CONSTRAINTS" ]; then
  [ -f "$CONSTRAINTS" ] || { echo "setup: no constraints file $CONSTRAINTS (CONSTRAINTS= for none)" >&2; exit 1; }
  pins=(-c "$CONSTRAINTS")
fi
# Reinstall only when pyproject.toml or the constraints changed since the last install.
stamp="$VENV/.grasp-transfer-installed"
want="$(sha256sum pyproject.toml | cut -d' ' -f1) $([ -n "$CONSTRAINTS" ] && sha256sum "$CONSTRAINTS" | cut -d' ' -f1) $EXTRAS"
installed_now=0
if [ ! -f "$stamp" ] || [ "$(cat "$stamp")" != "$want" ]; then
  echo "setup: installing grasp-transfer[$EXTRAS] into $VENV${CONSTRAINTS:+ (versions from $CONSTRAINTS)}"
  "$VENV/bin/python" -m pip install -q --upgrade pip
  "$VENV/bin/python" -m pip install -q "${pins[@]}" -e ".[$EXTRAS]"
  echo "$want" > "$stamp"
  installed_now=1
fi

# --- the compiled loops --------------------------------------------------------------------------
# numba compiles the planner's loops (pipeline/_compiled.py) on their first use and caches them
# beside the sources: the first plan takes 20-90 s longer than the next. One small plan after an
# install compiles them, so that a user's first plan, and every `docker run --rm` of the image, does
# not pay for it. Where it fails, it says so and the set-up goes on (the tests say what is wrong).
if [ "$installed_now" = 1 ]; then
  echo "setup: compiling the planner's loops (one plan on a bundled object)"
  warm="$(mktemp -d)"
  "$VENV/bin/grasp-transfer" plan --demo rim-water_glass --object tea_cup_1 --out "$warm/plan.json" \
    >"$warm/log" 2>&1 || echo "setup: the compiling plan failed (set-up goes on): $(tail -n 1 "$warm/log")" >&2
  rm -rf "$warm"
fi
