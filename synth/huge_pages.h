// Transparent huge pages for the stages' large buffers. On virtual machines a first-touch
// page fault with 4 KB pages costs microseconds, a sizeable share of a stage that streams
// hundreds of MB through fresh memory; with 2 MB pages it is one fault per 512. The advice
// must come before the first touch, and is harmless where THP is off ("never") or on for
// everything ("always").
#pragma once

#include <cstddef>
#include <vector>

namespace btf {

// Asks for huge pages on the whole 2 MB pages inside [data, data + bytes).
void adviseHugePages(void* data, size_t bytes);

// Faults in the pages of [data, data + bytes) from all threads (MADV_POPULATE_WRITE, where
// the kernel has it): a first touch costs the same in the kernel whoever makes it, and a
// serial fill would make it on one core (0.03-0.6 s for stones' 309 MiB raw BTF, by what the
// host still backs).
void populateInParallel(void* data, size_t bytes);

// Sizes `v` to n zeros, with the advice given before resize() writes them (reserve() maps
// without touching) and the pages faulted in in parallel.
void resizeWithHugePages(std::vector<float>& v, size_t n);

}  // namespace btf
