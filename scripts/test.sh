#!/usr/bin/env bash
# The README's test command: install what is missing, build, run the whole test suite.
# Extra arguments go to ctest (e.g. -L unit, -R Lighting).
#   --sanitize       AddressSanitizer + UndefinedBehaviorSanitizer build in build-asan/
#                    (no benchmarks), labels unit and e2e
#   --sanitize=unit  the same without the GL runtime: label unit only
#   --sanitize=readers  only the readers' tests (fuzz crashers, corruption, hostile scenes,
#                    scene, image, banded pixel reads, EXR attribute sizes, environment maps'
#                    fuzz replay, image names, package reader, raw BTF, Bonn .btf, atomic
#                    writes, limits), 100 corrupted copies per seed file: what .ci/run runs
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/setup.sh
if [[ "${1:-}" == --sanitize* ]]; then
  mode=${1#--sanitize}
  shift
  runtime=ON labels="unit|e2e" targets=() filter=()
  [ "$mode" = "=unit" ] && runtime=OFF labels="unit"
  if [ "$mode" = "=readers" ]; then
    runtime=OFF labels="unit"
    for t in synth_corrupt_inputs synth_corrupt_scenes synth_package synth_raw_io \
             synth_import_names core_scene core_image core_pixel_read core_exr_attribute_size \
             core_environment_fuzz_replay core_atomic_file core_limits export_bonn \
             export_corrupt_bonn; do targets+=(--target "test_${t}_test"); done
    # Of the package tests, the reader's (both versions): each test process compresses its
    # fixture first, and the writer's and stage 2's run in the full --sanitize.
    filter=(-R '^(Crashers|Corruption|HostileScenes|RawIo|Scene|Image|PixelRead|ExrAttributeSize|EnvironmentFuzzReplay|ImportNames|Bonn(Btf|Corruption|Crashers)|AtomicFile|Limits)\.|^Package\.(RoundTripIsBitExact|Reader|Version1|SurfaceRead)')
    # A corrupted raw BTF is read far more slowly under ASan than optimised: 100 copies per
    # seed file instead of 250 keep .ci/run inside its 30 minutes; the normal suite reads all.
    export BTF_CORRUPTION_VARIANTS=${BTF_CORRUPTION_VARIANTS:-100}
  fi
  # Ninja builds the test programs side by side (make runs several --target one at a time);
  # an existing folder keeps the generator it was made with.
  generator=()
  command -v ninja >/dev/null && [ ! -f build-asan/CMakeCache.txt ] && generator=(-G Ninja)
  launcher=()
  command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
  # -O1 -g1, the level the sanitizers' documentation advises: far quicker to compile than
  # -O2 -g, and still the line numbers a report's stack trace needs.
  flags="-O1 -g1 -DNDEBUG"
  cmake -S . -B build-asan "${generator[@]}" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DBTF_SANITIZE=ON \
    -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="$flags" -DCMAKE_C_FLAGS_RELWITHDEBINFO="$flags" \
    -DBTF_BUILD_BENCH=OFF -DBTF_BUILD_RUNTIME="$runtime" "${launcher[@]}" >/dev/null
  jobs=$(nproc 2>/dev/null || echo 2)
  cmake --build build-asan -j "$jobs" "${targets[@]}" 2>&1 | grep -vE '^\[ *[0-9/]+%?\] (Building|Linking|Built)' || true
  test "${PIPESTATUS[0]}" -eq 0
  # Any report fails its test: UBSan halts on the first finding; leaks inside Mesa's driver
  # are suppressed (tests/sanitize/lsan.supp says why), every other leak is reported.
  export ASAN_OPTIONS=detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=0
  export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
  export LSAN_OPTIONS=suppressions=$PWD/tests/sanitize/lsan.supp:print_suppressions=0
  exec ctest --test-dir build-asan --output-on-failure -j "$jobs" -L "$labels" "${filter[@]}" "$@"
fi
./scripts/build.sh
jobs=$(nproc 2>/dev/null || echo 2)
ctest --test-dir build --output-on-failure -j "$jobs" "$@"
