#!/usr/bin/env bash
# The runtime table on a machine with a GPU (README, "Measurements"), in under 5 minutes on
# 16 cores: builds what it needs (build-gpu/, Release, only the two benchmarks and
# btf-synth), synthesizes a stones package, then runs
#   bench-gl_runtime_sweep  interpolations x presets and relief steps, error vs frame time
#   bench-gl_environment    BTF and relief under the directional light, the sky and both,
#                           and the refold time when the sky turns
# through EGL's device platform (the GPU's driver, not llvmpipe). JSON and logs land in
# $OUT (or out/gpu/). Each run has its own timeout, so one slow step cannot eat the budget.
# usage: bench/gpu.sh [--quick]      --quick: 512x512 frames and fewer rounds (about 2 min)
set -euo pipefail
cd "$(dirname "$0")/.."
out=${OUT:-out/gpu}
mkdir -p "$out"
size=1024x768 rounds=3 frames=10
if [ "${1:-}" = --quick ]; then size=512x512 rounds=2 frames=5; fi
export BTF_EGL_PLATFORM=${BTF_EGL_PLATFORM:-device}
jobs=$(nproc 2>/dev/null || echo 4)

log() { echo "gpu.sh: $*" | tee -a "$out/gpu.log"; }
log "start $(date -u +%FT%TZ) on $(nproc) cores; EGL platform $BTF_EGL_PLATFORM"
command -v nvidia-smi >/dev/null && nvidia-smi --query-gpu=name,driver_version --format=csv \
  | tee -a "$out/gpu.log" || true

if [ ! -x build-gpu/bin/bench-gl_environment ]; then
  cmake -S . -B build-gpu -DCMAKE_BUILD_TYPE=Release >"$out/configure.log" 2>&1
  timeout 240 cmake --build build-gpu -j "$jobs" \
    --target btf-synth bench-gl_runtime_sweep bench-gl_environment >"$out/build.log" 2>&1
fi
log "built"

package=$out/stones.btf.exr
if [ ! -f "$package" ]; then
  # the default stones at R = 64 and 1 spp: the package the README's runtime rows use
  timeout 120 build-gpu/bin/btf-synth scenes/stones.json --set btf.spp=1 -q -o "$package"
fi
log "package $(du -h "$package" | cut -f1)"

timeout 120 build-gpu/bin/bench-gl_environment "$package" --size "$size" --frames "$frames" \
  --rounds "$rounds" -o "$out/environment.json" | tee "$out/environment.txt"
log "environment table done"
timeout 150 build-gpu/bin/bench-gl_runtime_sweep --size "$size" --frames "$frames" \
  --rounds "$rounds" --threads "$jobs" -o "$out/runtime_sweep.json" >"$out/runtime_sweep.log" 2>&1 \
  || log "runtime sweep: exit $? (see runtime_sweep.log)"
log "done $(date -u +%FT%TZ)"
