// The ranges every quantity that enters from outside must lie in, one row each. They are
// checked where data enters (the scene reader and its --set overrides, the package reader,
// the raw BTF reader), with one error line naming `key`; code inside asserts them.
#pragma once

#include "core/directions.h"

#include <cstdint>
#include <iterator>
#include <string>

namespace btf {

struct Limit {
    const char* key;  // the scene key, as error messages name it
    int64_t min;
    int64_t max;
    constexpr bool admits(int64_t value) const { return value >= min && value <= max; }
};

// btf.resolution R (also a power of two): 8 is the smallest R whose pyramid has a Laplacian
// level above the 4 x 4 Gaussian one; at 4096 the raw BTF (R^2 x 81^2 RGB floats) is already
// 1.3 TB, so more is a typo.
inline constexpr Limit kResolution{"btf.resolution", 8, 4096};
// Stratified samples per pixel: 65536 = 256 x 256 strata, a cap on run time.
inline constexpr Limit kSpp{"btf.spp", 1, 65536};
// PCA components per channel: at most the 81 x 81 values one ABRDF has.
inline constexpr Limit kComponents{"btf.components", 0, int64_t{kDirectionCount} * kDirectionCount};
// The N of btf.border "impute-N": each pass is one more PCA of every level, re-estimating the
// empty pixels (thesis 3.4); 100 is a cap on run time.
inline constexpr Limit kImputePasses{"btf.border", 1, 100};
// Interreflection: after 16 bounces at albedo 0.5, 0.5^16 = 1.5e-5 of the light is left.
inline constexpr Limit kBounces{"interreflection.bounces", 0, 16};
inline constexpr Limit kBounceSamples{"interreflection.samples", 1, 65536};
// Side of a generated texture or height map: 8192 keeps one RGBA float texture at 1 GiB.
// The height map needs 2 samples per side (one cell) to have a slope at all.
inline constexpr Limit kTextureSize{"size", 1, 8192};
inline constexpr Limit kHeightSize{"height.size", 2, 8192};
// Tiles of a curved base per direction (base.params.repeat): more is a typo, not a surface.
inline constexpr Limit kBaseRepeat{"base.params.repeat", 1, 4096};

// Every row, for the test that walks the table.
inline constexpr Limit kLimits[] = {kResolution,   kSpp,        kComponents,
                                    kImputePasses, kBounces,    kBounceSamples,
                                    kTextureSize,  kHeightSize, kBaseRepeat};

// JSON read from outside: scene files nest 4 levels and hold a few kilobytes (textures are
// files of their own), so 64 levels and 16 MiB are far beyond any scene and well within what
// the parser and its recursive walks handle.
inline constexpr int kMaxJsonDepth = 64;
inline constexpr int64_t kMaxSceneFileBytes = int64_t{16} << 20;

// Ranges of command-line values (not scene keys, so not in kLimits, which the scene tests
// walk), checked where the command line is read.
// A rendered or traced image's side (btf-view --size, the window, btf-check's Embree images,
// the curved tracer): OpenGL 4.5 guarantees textures and framebuffers up to 16384.
inline constexpr Limit kImageSide{"image side", 1, 16384};
// btf-check: --size (image side per pair), --spp (k x k samples per pixel, each a full image),
// and the side both renderers then draw, k x size: at 8192 one RGBA float image is 1 GiB.
inline constexpr Limit kCheckSize{"--size", 1, 4096};
inline constexpr Limit kCheckSpp{"--spp", 1, 256};
inline constexpr Limit kCheckDrawnSide{"--size x sqrt(--spp)", 1, 8192};
// Curved ground truth: samples per pixel and axis (16 x 16 = 256, as btf-check's --spp).
inline constexpr Limit kCurvedSamplesPerAxis{"samples per axis", 1, 16};
static_assert(kCheckSize.max <= kCheckDrawnSide.max && kCheckDrawnSide.max <= kImageSide.max,
              "btf-check's images are traced and rendered images");
static_assert(kCurvedSamplesPerAxis.max * kCurvedSamplesPerAxis.max == kCheckSpp.max,
              "btf-check's curved side takes every --spp it admits");

// What a file can hold once decoded, checked against what its header declares before the
// reader allocates for it: deflate (the zip compression of every EXR written here, and PNG's)
// expands at most 1032:1 (258-byte matches in 2 bits); 1100 leaves room for chunk tables and
// headers, the slack for files of a few bytes.
inline constexpr double kMaxDecodedPerFileByte = 1100.0;
inline constexpr double kDecodedSlackBytes = 1 << 20;
constexpr bool fileCanHold(double decoded_bytes, double file_bytes) {
    return decoded_bytes <= kMaxDecodedPerFileByte * file_bytes + kDecodedSlackBytes;
}

constexpr bool isPowerOfTwo(int64_t x) {
    return x > 0 && (x & (x - 1)) == 0;
}
static_assert(isPowerOfTwo(kResolution.min) && isPowerOfTwo(kResolution.max));

// "[min, max]", for error messages.
inline std::string rangeText(const Limit& limit) {
    return "[" + std::to_string(limit.min) + ", " + std::to_string(limit.max) + "]";
}

}  // namespace btf
