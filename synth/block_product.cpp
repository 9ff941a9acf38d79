#include "synth/block_product.h"

#include <algorithm>
#include <cstring>
#include <string>
#include <vector>

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
#include <immintrin.h>
#define BTF_BLOCK_PRODUCT_ISA 1
#endif

#define BTF_INLINE inline __attribute__((always_inline))

namespace btf {
namespace {

using Index = std::ptrdiff_t;

namespace baseline {
#include "synth/block_product_kernel.inc"
}  // namespace baseline

#ifdef BTF_BLOCK_PRODUCT_ISA
#pragma GCC push_options
#pragma GCC target("avx2")
#define BTF_KERNEL_AVX2 1
namespace avx2 {
#include "synth/block_product_kernel.inc"
}  // namespace avx2
#undef BTF_KERNEL_AVX2
#pragma GCC pop_options

#pragma GCC push_options
#pragma GCC target("avx512f")
#define BTF_KERNEL_AVX512 1
namespace avx512 {
#include "synth/block_product_kernel.inc"
}  // namespace avx512
#undef BTF_KERNEL_AVX512
#pragma GCC pop_options

// Block shapes sized to the register file: 16 accumulators and 8 operands of the 32 zmm
// registers; the same in ymm pairs within 16 registers; half of that in the 16 xmm registers
// of the baseline (its 2 x 2 dot blocks spilled: 57 ms a product at b = 4 against 54 with
// 1 x 2, stones' level 0, bench-pca --kernels).
__attribute__((target("avx512f"))) void runAvx512(const BlockProductArgs& a, double* lanes) {
    avx512::run<4, 4, 2, 8>(a, lanes);
}
__attribute__((target("avx2"))) void runAvx2(const BlockProductArgs& a, double* lanes) {
    avx2::run<2, 2, 1, 4>(a, lanes);
}
#endif

void runBaseline(const BlockProductArgs& a, double* lanes) {
    baseline::run<1, 2, 1, 2>(a, lanes);
}

using Kernel = void (*)(const BlockProductArgs&, double*);

struct Choice {
    Kernel kernel;
    const char* isa;
};

Choice choose() {
#ifdef BTF_BLOCK_PRODUCT_ISA
    __builtin_cpu_init();
    if (__builtin_cpu_supports("avx512f")) return {&runAvx512, "avx512f"};
    if (__builtin_cpu_supports("avx2")) return {&runAvx2, "avx2"};
#endif
    return {&runBaseline, "baseline"};
}

const Choice& chosen() {
    static const Choice c = choose();
    return c;
}

void runKernel(Kernel kernel, const BlockProductArgs& a) {
    // The dot products' partial sums, eight lanes each, zero to start.
    std::vector<double> lanes(size_t(8 * a.count * a.b), 0.0);
    kernel(a, lanes.data());
}

}  // namespace

void blockProduct(const BlockProductArgs& a) {
    runKernel(chosen().kernel, a);
}

bool blockProductWith(const char* isa, const BlockProductArgs& a) {
    chosen();  // initialises the CPU check
    const std::string name = isa;
    Kernel kernel = nullptr;
    if (name == "baseline") kernel = &runBaseline;
#ifdef BTF_BLOCK_PRODUCT_ISA
    if (name == "avx2" && __builtin_cpu_supports("avx2")) kernel = &runAvx2;
    if (name == "avx512f" && __builtin_cpu_supports("avx512f")) kernel = &runAvx512;
#endif
    if (!kernel) return false;
    runKernel(kernel, a);
    return true;
}

const char* blockProductIsa() {
    return chosen().isa;
}

}  // namespace btf
