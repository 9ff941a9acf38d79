#include "synth/huge_pages.h"

#include <sys/mman.h>

#include <cstdint>

namespace btf {

void adviseHugePages(void* data, size_t bytes) {
    constexpr uintptr_t kHugePage = uintptr_t(2) << 20;
    const uintptr_t first = reinterpret_cast<uintptr_t>(data);
    const uintptr_t begin = (first + kHugePage - 1) & ~(kHugePage - 1);
    const uintptr_t end = (first + bytes) & ~(kHugePage - 1);
    if (end > begin) madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
}

void resizeWithHugePages(std::vector<float>& v, size_t n) {
    v.clear();
    v.reserve(n);
    adviseHugePages(v.data(), n * sizeof(float));
    v.resize(n);
}

}  // namespace btf
