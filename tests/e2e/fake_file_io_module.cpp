// A stand-in for libbtf_file_io.so from another build (tests/e2e/file_io_module_test.cpp): its
// entry returns a table whose ABI is not btf-synth's, and nothing else.
#include "synth/file_io.h"

extern "C" __attribute__((visibility("default"))) const btf::FileIoModule* btf_file_io_module() {
    static btf::FileIoModule table;
    table.abi = btf::kFileIoAbi + 1;
    return &table;
}
