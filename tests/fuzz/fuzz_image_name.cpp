// libFuzzer entry point of target 'image_name' (tests/fuzz/fuzz_targets.h, scripts/fuzz.sh).
#include "fuzz/fuzz_targets.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    btf::fuzz::imageName(data, size);
    return 0;
}
