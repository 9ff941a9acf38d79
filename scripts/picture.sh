#!/usr/bin/env bash
# Renders a picture of a package with btf-view's headless renderer: relief (close-up),
# BTF (lod 0) and the mixed renderer side by side, converted from linear radiance to sRGB;
# for a flat base a second row shows the same three under the Preetham sky alone (the sun
# where the directional light is, btf-view --environment sky --no-light).
# usage: scripts/picture.sh SCENE.json PACKAGE.btf.exr OUT.png
set -euo pipefail
cd "$(dirname "$0")/.."
scene=$1 package=$2 out=$3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
view=(--view 55,30 --light 45,200 --size 480x360)
sky=(--environment sky --sun 45,200 --no-light)
panels=()
rows=1
render() {  # NAME FLAGS...: one panel of the picture
  local name=$1
  shift
  "${BTF_BIN:-./build/bin}/btf-view" "$package" --headless -q "${view[@]}" "$@" -o "$tmp/$name.exr"
  panels+=("$tmp/$name.exr")
}
render relief --mode relief
render btf --mode btf --lod 0
render mixed --mode mixed
# curved bases are lit by the directional light only (README, btf-view)
if ! grep -Eq '"shape" *: *"(torus|sphere)"' "$scene"; then
  render relief_sky --mode relief "${sky[@]}"
  render btf_sky --mode btf --lod 0 "${sky[@]}"
  render mixed_sky --mode mixed "${sky[@]}"
  rows=2
fi
oiiotool "${panels[@]}" --mosaic "3x$rows" \
  --colorconvert linear sRGB --ch R,G,B -d uint8 -o "$tmp/picture.png"
mv "$tmp/picture.png" "$out"
