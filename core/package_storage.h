// Compact package storage (README, "Package file"; btf:storage = compact): which values each
// part keeps and how they are encoded, so that a compact package in memory holds exactly the
// values its file stores and the GPU samples. Everything here rounds once, before anything
// consumes the values: the scene reader quantizes the height and colour maps before the
// synthesizer triangulates and traces them (one surface: Embree traces what the package
// stores), and packing quantizes the BTF parts; writing and reading are then lossless.
//
// Encodings of a part (attribute btf:encoding on the part):
//   float    32-bit float, as the float storage keeps every part
//   half     EXR HALF; the GPU texture is 16-bit float
//   srgb8    EXR HALF holding integer codes 0..255: RGB = the sRGB decoding of the code
//            (IEC 61966-2-1), A = code / 255; the GPU texture is SRGB8(_ALPHA8)
//   unorm16  EXR UINT holding codes 0..65535: value = code / 65535; the GPU texture is
//            16-bit unsigned normalized
//   unorm8   EXR HALF holding codes 0..255: value = code / 255 (how an 8-bit texture file
//            reads, core/image.h); the GPU texture is 8-bit unsigned normalized
#pragma once

#include "core/image.h"
#include "core/modes.h"

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>

namespace btf {

class DirectionSet;
struct Package;
struct Scene;

enum class PartEncoding { Float, Half, Srgb8, Unorm16, Unorm8 };
const char* encodingName(PartEncoding encoding);
std::optional<PartEncoding> parseEncoding(const std::string& name);

// Largest finite half: values beyond it have no half encoding.
inline constexpr float kHalfMax = 65504.0f;

// v rounded to the nearest half (ties to even); |v| must not exceed kHalfMax.
float roundToHalf(float v);

// unorm8: code / 255 (correctly rounded) and the nearest code.
float unorm8Value(int code);
uint8_t unorm8Code(float v);

// unorm16: code / 65535 (correctly rounded), the nearest code, and the largest code whose
// value does not exceed v (for values that may only be rounded down, the cone ratios).
float unorm16Value(uint16_t code);
uint16_t unorm16Code(float v);
uint16_t unorm16FloorCode(float v);

// sRGB: the linear value of code 0..255 (decoded in double, rounded once) and the code whose
// value is nearest to a linear v in [0, 1].
float srgb8Value(int code);
uint8_t srgb8Code(float linear);

// How compact storage keeps a colour map (RGB[A]; A linear): float for a 1 x 1 constant or a
// value beyond half range; unorm8 when every value is a multiple of 1/255 up to float rounding
// (an 8-bit source, kept up to that rounding); srgb8 when every value lies in [0, 1] and no non-zero value
// would become zero (a Cook-Torrance m must stay > 0); half otherwise.
PartEncoding colourMapEncoding(const Image& image);

// The values `encoding` keeps: rounds every texel in place (srgb8: RGB through the sRGB codes,
// A through code / 255; unorm8 and unorm16: nearest code). Half keeps a value above 1 above 1, so the
// encoding colourMapEncoding chooses for the result is the same.
void quantizeImage(Image& image, PartEncoding encoding);

// The scene as a compact package stores it: the height map as unorm16, each colour map with
// colourMapEncoding. Idempotent. The scene reader calls it for btf.storage = compact.
void quantizeForStorage(Scene& scene);

// Compact storage of the parts that come from the scene (package_surface.h): sets the
// storage and encodings in the header, rounds the relief map's heights (unorm16, slopes
// derived again from them) and cone ratios (rounded down: a smaller cone never steps over
// the surface) and the colour maps. Idempotent.
void compactSurfaceParts(Package& package);

// Compact storage of the BTF parts: each component's weights and eigen-ABRDF are scaled by
// reciprocal powers of two so that both have about the same largest magnitude (the products
// the reconstruction sums are unchanged, bit for bit) and rounded to half; the index maps are
// the 8-bit ones of compactIndexMaps. Values far below a component's peak (2^-24 of it and
// less, no part of any reconstructed value that counts) become half subnormals or 0. Throws
// Error when a component's products exceed about 1e9 (then neither factor fits half range).
void compactBtfParts(Package& package);

// The index maps of a compact package, computed from its direction set (buildIndexMap), not
// stored in the file: indices as they are, weights rounded to multiples of 1/255 that sum to
// exactly 1 (largest remainders), as the GPU's 8-bit texture holds them.
void compactIndexMaps(const DirectionSet& set, Image& index, Image& weight);

// A part in the codes its compact encoding stores and the GPU takes (runtime/textures.h), row
// 0 first, `channels` per texel: half bits or unorm16 codes (2 bytes each, native order), or
// srgb8 / unorm8 codes (1 byte). Immutable once read, so copies share the data.
struct StoredTexels {
    PartEncoding encoding = PartEncoding::Float;
    int width = 0, height = 0, channels = 0;
    std::shared_ptr<const uint8_t[]> data;

    bool empty() const { return !data; }
    size_t bytes() const;
};

// A package's parts kept as stored texels, by part name (readPackage with PackageForm::Stored).
using StoredParts = std::map<std::string, StoredTexels>;

// 2 for half and unorm16, 1 for srgb8 and unorm8 (float has no stored texels).
size_t storedChannelBytes(PartEncoding encoding);

// The value of stored channel value i (decoded as readPackage decodes it).
float storedValue(const StoredTexels& texels, size_t i);

// compactIndexMaps as the GPU's unorm8 textures hold them: index codes = the direction
// indices (a set has at most kMaxDirections <= 256), weight codes = weight x 255. Built once
// per set and process; the references stay valid.
const StoredTexels& compactIndexCodes(const DirectionSet& set);
const StoredTexels& compactIndexWeightCodes(const DirectionSet& set);

// The srgb8 / unorm8 code 0..255 a half with these bits holds, or -1 when it holds no code.
int halfBitsToCode(uint16_t bits);

}  // namespace btf
