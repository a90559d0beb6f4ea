#!/usr/bin/env bash
# Installs the Debian packages dryconv needs, without recommends (liggghts would otherwise pull
# in ParaView). Silent and quick when everything is already there. DEPS=no skips it (LIGGGHTS
# built from source, another distribution, no root: CMake then finds or misses the tools).
# `install_deps.sh paraview` installs the optional pictures' packages instead: Debian's ParaView
# (pvbatch, and python3-paraview, its Python modules: a Recommends only), xvfb and xauth (it
# renders headless only under xvfb-run, which needs xauth). python3-vtk9 conflicts with
# python3-paraview: it is refused rather than removed.
set -euo pipefail

if [ "${DEPS:-auto}" = "no" ]; then
  exit 0
fi
if ! command -v dpkg-query >/dev/null 2>&1; then
  echo "dryconv: not a Debian system: skipping the package step (install LIGGGHTS 3.8, MPI," \
       "CMake, GoogleTest and Python's numpy, matplotlib and pytest yourself; DEPS=no" \
       "silences this)" >&2
  exit 0
fi

PACKAGES=(liggghts libliggghts-dev openmpi-bin libopenmpi-dev cmake g++ make libgtest-dev
          python3-numpy python3-matplotlib python3-pytest)
if [ "${1:-}" = "paraview" ]; then
  PACKAGES=(paraview python3-paraview xvfb xauth)
  if dpkg-query -W -f='${Status}' python3-vtk9 2>/dev/null | grep -q "install ok installed"; then
    echo "error: python3-vtk9 is installed and conflicts with ParaView's python3-paraview;" \
         "remove it first (apt-get remove python3-vtk9) to render with pvbatch" >&2
    exit 1
  fi
elif [ -n "${1:-}" ]; then
  echo "error: tools/install_deps.sh takes no argument or 'paraview', not '$1'" >&2
  exit 2
fi

missing=()
for pkg in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$pkg")
  fi
done
[ ${#missing[@]} -eq 0 ] && exit 0

if [ "$(id -u)" -eq 0 ]; then
  as_root=()
elif command -v sudo >/dev/null 2>&1 && sudo -n true 2>/dev/null; then
  as_root=(sudo)
else
  echo "error: missing Debian packages: ${missing[*]}" >&2
  echo "       installing them needs root; run as root (or with sudo):" >&2
  echo "       apt-get install --no-install-recommends ${missing[*]}" >&2
  exit 1
fi

echo "dryconv: installing Debian packages: ${missing[*]}"
"${as_root[@]}" apt-get update -qq
DEBIAN_FRONTEND=noninteractive "${as_root[@]}" apt-get install -y -qq --no-install-recommends \
  "${missing[@]}" >/dev/null
