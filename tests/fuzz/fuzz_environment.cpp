// libFuzzer entry point of target 'environment' (tests/fuzz/fuzz_targets.h, scripts/fuzz.sh).
#include "fuzz/fuzz_targets.h"

// OpenImageIO 2.4's PNG reader leaks its error string when libpng longjmps out of a corrupt
// file (PNGInput::PngReadCallback): a few bytes per refused PNG, in a library, not ours. The
// suppression names that frame, which only the slow unwinder sees (the system libraries have
// no frame pointers): slower per input, but every other leak still counts.
extern "C" const char* __lsan_default_suppressions() {
    return "leak:OpenImageIO_v2_4::PNGInput::PngReadCallback\n";
}
extern "C" const char* __asan_default_options() {
    return "fast_unwind_on_malloc=0";
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    btf::fuzz::environment(data, size);
    return 0;
}
