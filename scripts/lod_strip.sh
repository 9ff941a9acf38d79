#!/usr/bin/env bash
# The level-of-detail transition moving away from the surface (thesis fig. 5.2): one row of
# mixed-renderer frames at distances D0 * 2^k, and below it the false-colour lod of the same
# frames (blue: relief, cyan: the relief/BTF blend, green: lod 0 BTF, yellow to magenta:
# coarser levels).
# usage: scripts/lod_strip.sh PACKAGE.btf.exr OUT.png [D0=0.35] [STEPS=6]
set -euo pipefail
cd "$(dirname "$0")/.."
package=$1 out=$2 d0=${3:-0.35} steps=${4:-6}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
images=() lods=()
for k in $(seq 0 $((steps - 1))); do
  d=$(python3 -c "print($d0 * 2 ** $k)")
  common=(--headless -q --view 45,30 --light 45,200 --size 256x256 --distance "$d" --mode mixed)
  ./build/bin/btf-view "$package" "${common[@]}" -o "$tmp/m$k.exr"
  ./build/bin/btf-view "$package" "${common[@]}" --show-lod -o "$tmp/l$k.exr"
  images+=("$tmp/m$k.exr") lods+=("$tmp/l$k.exr")
done
oiiotool "${images[@]}" --mosaic "${steps}x1" --colorconvert linear sRGB --ch R,G,B -o "$tmp/a.exr"
oiiotool "${lods[@]}" --mosaic "${steps}x1" --ch R,G,B -o "$tmp/b.exr"
oiiotool "$tmp/a.exr" "$tmp/b.exr" --mosaic 1x2 -d uint8 -o "$tmp/strip.png"
mv "$tmp/strip.png" "$out"
