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

// Sizes `v` to n zeros, with the advice given before resize() writes them: reserve() maps
// without touching.
void resizeWithHugePages(std::vector<float>& v, size_t n);

}  // namespace btf
