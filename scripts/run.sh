#!/usr/bin/env bash
# The README's main command: install what is missing, build, synthesize the default scene
# (scenes/stones.json) into out/stones.btf.exr, and write a picture of it to out/stones.png.
# Extra arguments go to btf-synth (e.g. --set btf.spp=1).
set -euo pipefail
cd "$(dirname "$0")/.."
scene=${SCENE:-scenes/stones.json}
name=$(basename "$scene" .json)
./scripts/setup.sh
./scripts/build.sh
mkdir -p out
./build/bin/btf-synth "$scene" -o "out/$name.btf.exr" --stats "out/$name.stats.json" "$@"
./scripts/picture.sh "$scene" "out/$name.btf.exr" "out/$name.png"
echo "wrote out/$name.btf.exr, out/$name.stats.json and out/$name.png"
