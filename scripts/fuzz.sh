#!/usr/bin/env bash
# Fuzzes the readers with libFuzzer (README, "Hardening"); not part of CI.
#   scripts/fuzz.sh                 every target, 600 s each, one after the other
#   scripts/fuzz.sh TARGET [SECONDS] one target (scene, package, raw, raw_part, image_name, bonn,
#                                   environment)
# Builds tests/fuzz/ into build-fuzz/ with clang-14 (installed here on demand: the project's
# own build and CI need no clang). Each target starts from its seed corpus in
# tests/fuzz/corpus/TARGET/ and grows a working corpus in build-fuzz/corpus/TARGET/; a crash
# is written to tests/fuzz/crashers/TARGET/, where the unit suite replays it in every test run
# (tests/synth/corrupt_inputs_test.cpp; bonn: tests/export/corrupt_bonn_test.cpp; environment:
# tests/core/environment_fuzz_replay_test.cpp).
set -euo pipefail
cd "$(dirname "$0")/.."
targets=(scene package raw raw_part image_name bonn environment)
if [ $# -ge 1 ]; then
  [[ " ${targets[*]} " == *" $1 "* ]] || { echo "fuzz.sh: unknown target '$1' (${targets[*]})" >&2; exit 2; }
  targets=("$1")
fi
seconds=${2:-600}

./scripts/setup.sh
need=()
for p in clang-14 libclang-rt-14-dev; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || need+=("$p")
done
if [ ${#need[@]} -gt 0 ]; then
  echo "fuzz.sh: installing ${need[*]}" >&2
  sudo_cmd=()
  [ "$(id -u)" -ne 0 ] && sudo_cmd=(sudo)
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${need[@]}"
fi

launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
if [ ! -f build-fuzz/Makefile ]; then
  cmake -S tests/fuzz -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14 "${launcher[@]}" >/dev/null
fi
cmake --build build-fuzz -j "$(nproc)" 2>&1 | grep -E "error|warning:" || true
test "${PIPESTATUS[0]}" -eq 0

for t in "${targets[@]}"; do
  mkdir -p "build-fuzz/corpus/$t" "tests/fuzz/crashers/$t"
  echo "fuzz.sh: $t for $seconds s" >&2
  # 2 GiB: no input of a few kilobytes justifies more (-malloc_limit_mb follows it); 30 s
  # per input: a reader that takes longer hangs as far as a server is concerned.
  status=0
  "build-fuzz/bin/fuzz-$t" "build-fuzz/corpus/$t" "tests/fuzz/corpus/$t" \
    -max_total_time="$seconds" -rss_limit_mb=2048 -timeout=30 -max_len=262144 \
    -artifact_prefix="tests/fuzz/crashers/$t/" -print_final_stats=1 || status=$?
  [ "$status" -eq 0 ] || { echo "fuzz.sh: $t found a crash (tests/fuzz/crashers/$t/)" >&2; exit 1; }
done
