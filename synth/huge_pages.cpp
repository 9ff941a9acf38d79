#include "synth/huge_pages.h"

#include <sys/mman.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cstdint>

namespace btf {

void adviseHugePages(void* data, size_t bytes) {
    constexpr uintptr_t kHugePage = uintptr_t(2) << 20;
    const uintptr_t first = reinterpret_cast<uintptr_t>(data);
    const uintptr_t begin = (first + kHugePage - 1) & ~(kHugePage - 1);
    const uintptr_t end = (first + bytes) & ~(kHugePage - 1);
    if (end > begin) madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
}

void populateInParallel(void* data, size_t bytes) {
#ifdef MADV_POPULATE_WRITE
    constexpr uintptr_t kPage = uintptr_t(4) << 10, kChunk = uintptr_t(32) << 20;
    const uintptr_t begin = (reinterpret_cast<uintptr_t>(data) + kPage - 1) & ~(kPage - 1);
    const uintptr_t end = (reinterpret_cast<uintptr_t>(data) + bytes) & ~(kPage - 1);
    if (end <= begin) return;
    const size_t chunks = size_t((end - begin + kChunk - 1) / kChunk);
    tbb::parallel_for(size_t(0), chunks, [&](size_t i) {
        const uintptr_t b = begin + i * kChunk, e = std::min(end, b + kChunk);
        // Advice only: where the kernel refuses (before Linux 5.14: EINVAL), the first
        // write faults the pages in as before.
        madvise(reinterpret_cast<void*>(b), e - b, MADV_POPULATE_WRITE);
    });
#else
    (void)data;
    (void)bytes;
#endif
}

void resizeWithHugePages(std::vector<float>& v, size_t n) {
    v.clear();
    v.reserve(n);
    adviseHugePages(v.data(), n * sizeof(float));
    populateInParallel(v.data(), n * sizeof(float));
    v.resize(n);
}

}  // namespace btf
