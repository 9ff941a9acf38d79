#!/usr/bin/env bash
# Renders a picture of a package with btf-view's headless renderer: relief (close-up),
# BTF (lod 0) and the mixed renderer side by side, converted from linear radiance to sRGB.
# usage: scripts/picture.sh SCENE.json PACKAGE.btf.exr OUT.png
set -euo pipefail
cd "$(dirname "$0")/.."
scene=$1 package=$2 out=$3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
view=(--view 55,30 --light 45,200 --size 480x360)
./build/bin/btf-view "$package" --headless -q "${view[@]}" --mode relief -o "$tmp/relief.exr"
./build/bin/btf-view "$package" --headless -q "${view[@]}" --mode btf --lod 0 -o "$tmp/btf.exr"
./build/bin/btf-view "$package" --headless -q "${view[@]}" --mode mixed -o "$tmp/mixed.exr"
oiiotool "$tmp/relief.exr" "$tmp/btf.exr" "$tmp/mixed.exr" --mosaic 3x1 \
  --colorconvert linear sRGB --ch R,G,B -d uint8 -o "$tmp/picture.png"
mv "$tmp/picture.png" "$out"
