// Stand-ins for libbtf_file_io.so (tests/e2e/file_io_module_test.cpp): as libstale_file_io.so,
// a module from another build, whose entry returns a table with another ABI and nothing
// else; as libforeign_file_io.so (BTF_FAKE_WITHOUT_ENTRY), a shared object without the entry.
#include "synth/file_io.h"

#ifdef BTF_FAKE_WITHOUT_ENTRY
extern "C" __attribute__((visibility("default"))) int btf_not_the_entry() {
    return 0;
}
#else
extern "C" __attribute__((visibility("default"))) const btf::FileIoModule* btf_file_io_module() {
    static btf::FileIoModule table;
    table.abi = btf::kFileIoAbi + 1;
    return &table;
}
#endif
