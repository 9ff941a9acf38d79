#!/usr/bin/env bash
# Installs the Debian 12 packages the project needs, only those missing (idempotent).
# Runs apt-get as root directly, or through sudo when not root.
set -euo pipefail

packages=(
  build-essential cmake pkg-config ninja-build
  libembree-dev libtbb-dev
  libopenimageio-dev libimath-dev libopenexr-dev openimageio-tools
  libeigen3-dev libspectra-dev
  libglfw3-dev python3-glad libglm-dev libimgui-dev libstb-dev
  libegl-dev libegl1 libegl-mesa0 libgl1-mesa-dri libgbm1 xvfb xauth
  libcli11-dev nlohmann-json3-dev libzip-dev
  libgtest-dev libbenchmark-dev
  python3 gnuplot-nox
  slurm-wlm munge
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0

echo "setup: installing ${missing[*]}" >&2
sudo_cmd=()
[ "$(id -u)" -ne 0 ] && sudo_cmd=(sudo)
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
