// Compact storage: the values each part keeps (core/package_storage.h).
#include "core/package_storage.h"

#include "core/directions.h"
#include "core/error.h"
#include "core/package.h"
#include "core/relief_map.h"
#include "core/scene.h"

#include <Imath/half.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <map>
#include <mutex>
#include <string>
#include <utility>

namespace btf {
namespace {

constexpr const char* kEncodingNames[] = {"float", "half", "srgb8", "unorm16", "unorm8"};
constexpr int kEncodingCount = 5;

// The 256 decoded sRGB codes, ascending.
const std::array<float, 256>& srgbTable() {
    static const std::array<float, 256> table = [] {
        std::array<float, 256> t{};
        for (int k = 0; k < 256; ++k) {
            const double c = k / 255.0;
            t[size_t(k)] = float(c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4));
        }
        return t;
    }();
    return table;
}

// Values a parallel pass over a part's data gives each task.
constexpr size_t kValuesPerTask = size_t(1) << 15;

float srgbQuantize(float v) {
    return srgb8Value(srgb8Code(v));
}

float alphaQuantize(float v) {
    return unorm8Value(unorm8Code(v));
}

}  // namespace

const char* encodingName(PartEncoding encoding) {
    return kEncodingNames[int(encoding)];
}

std::optional<PartEncoding> parseEncoding(const std::string& name) {
    for (int e = 0; e < kEncodingCount; ++e)
        if (name == kEncodingNames[e]) return PartEncoding(e);
    return std::nullopt;
}

float roundToHalf(float v) {
    return float(Imath::half(v));
}

float unorm8Value(int code) {
    return float(std::clamp(code, 0, 255)) / 255.0f;
}

uint8_t unorm8Code(float v) {
    // v x 255 + 0.5 is exact in float, so truncating it rounds half up, as lround does here
    return uint8_t(std::clamp(v, 0.0f, 1.0f) * 255.0f + 0.5f);
}

float unorm16Value(uint16_t code) {
    return float(code) / 65535.0f;
}

uint16_t unorm16Code(float v) {
    return uint16_t(std::clamp(v, 0.0f, 1.0f) * 65535.0f + 0.5f);  // as unorm8Code
}

uint16_t unorm16FloorCode(float v) {
    uint16_t code = unorm16Code(v);
    if (code > 0 && unorm16Value(code) > v) --code;
    return code;
}

float srgb8Value(int code) {
    return srgbTable()[size_t(std::clamp(code, 0, 255))];
}

uint8_t srgb8Code(float linear) {
    // Bucket b of [0, 1] starts its search at the first code whose value reaches b / 4096:
    // codes lie at least 3e-4 apart (the darkest step), so a few steps find the nearest.
    constexpr int kBuckets = 4096;
    static const std::array<uint8_t, kBuckets + 1> first = [] {
        std::array<uint8_t, kBuckets + 1> f{};
        const auto& t = srgbTable();
        for (int b = 0; b <= kBuckets; ++b) {
            const auto it = std::lower_bound(t.begin(), t.end(), float(b) / kBuckets);
            f[size_t(b)] = uint8_t(std::max<long>(long(it - t.begin()) - 1, 0));
        }
        return f;
    }();
    const auto& t = srgbTable();
    if (!(linear > 0.0f)) return 0;
    if (linear >= 1.0f) return 255;
    int k = first[size_t(linear * kBuckets)];
    while (k < 255 && t[size_t(k + 1)] <= linear) ++k;
    // t[k] <= linear < t[k + 1] (or k = 255): the nearer of the two
    if (k < 255 && t[size_t(k + 1)] - linear < linear - t[size_t(k)]) ++k;
    return uint8_t(k);
}

PartEncoding colourMapEncoding(const Image& image) {
    if (image.texelCount() <= 1) return PartEncoding::Float;
    // What the values allow, over chunks in parallel (a 512^2 map took tens of ms serially).
    struct Allows {
        bool large = false, eight_bit = true, unit = true;
    };
    const Allows allows = tbb::parallel_reduce(
        tbb::blocked_range<size_t>(0, image.data.size(), kValuesPerTask), Allows{},
        [&](const tbb::blocked_range<size_t>& range, Allows a) {
            for (size_t i = range.begin(); i != range.end() && !a.large; ++i) {
                const float v = image.data[i];
                if (!(std::abs(v) <= kHalfMax)) a.large = true;
                const bool alpha = image.channels == 4 && i % 4 == 3;
                // an 8-bit file reads as code x (1 / 255) in float (core/image.h), within
                // 1e-4 of a code after scaling; farther off, the values did not come from 8
                // bits
                if (std::abs(v * 255.0f - std::round(v * 255.0f)) > 1e-4f) a.eight_bit = false;
                if (v < 0.0f || v > 1.0f ||
                    (v > 0.0f && (alpha ? alphaQuantize(v) : srgbQuantize(v)) == 0.0f))
                    a.unit = false;
            }
            return a;
        },
        [](const Allows& a, const Allows& b) {
            return Allows{a.large || b.large, a.eight_bit && b.eight_bit, a.unit && b.unit};
        });
    if (allows.large) return PartEncoding::Float;
    return allows.eight_bit ? PartEncoding::Unorm8
           : allows.unit    ? PartEncoding::Srgb8
                            : PartEncoding::Half;
}

void quantizeImage(Image& image, PartEncoding encoding) {
    if (encoding == PartEncoding::Float) return;
    tbb::parallel_for(
        tbb::blocked_range<size_t>(0, image.data.size(), kValuesPerTask),
        [&](const tbb::blocked_range<size_t>& range) {
            for (size_t i = range.begin(); i != range.end(); ++i) {
                float& v = image.data[i];
                switch (encoding) {
                    case PartEncoding::Float:
                        break;
                    case PartEncoding::Half: {
                        const float h = roundToHalf(v);
                        // a value just above 1 stays above 1, so the map is not taken for an
                        // LDR one
                        v = v > 1.0f && h <= 1.0f ? roundToHalf(1.0f + 1.0f / 1024.0f) : h;
                        break;
                    }
                    case PartEncoding::Srgb8:
                        v = image.channels == 4 && i % 4 == 3 ? alphaQuantize(v) : srgbQuantize(v);
                        break;
                    case PartEncoding::Unorm16:
                        v = unorm16Value(unorm16Code(v));
                        break;
                    case PartEncoding::Unorm8:
                        v = unorm8Value(unorm8Code(v));
                        break;
                }
            }
        });
}

void quantizeForStorage(Scene& scene) {
    quantizeImage(scene.height, PartEncoding::Unorm16);
    for (Texture* t : {&scene.ambient, &scene.diffuse, &scene.specular})
        quantizeImage(t->image, colourMapEncoding(t->image));
}

void compactSurfaceParts(Package& p) {
    p.info.storage = PackageStorage::Compact;
    Image& relief = p.relief;
    if (!relief.empty()) {
        Image height(relief.width, relief.height, 1);
        for (size_t t = 0; t < relief.texelCount(); ++t)
            height.data[t] = unorm16Value(unorm16Code(relief.data[t * kReliefChannels]));
        // slopes from the rounded heights, as the shader derives them (relief_cell.glsl)
        const ReliefMap surface = buildReliefSurface(height, p.info.depth, p.info.tiled);
        for (size_t t = 0; t < relief.texelCount(); ++t) {
            float* texel = &relief.data[t * kReliefChannels];
            const float* s = &surface.texels.data[t * kReliefChannels];
            texel[kReliefHeight] = s[kReliefHeight];
            texel[kReliefCone] = unorm16Value(unorm16FloorCode(texel[kReliefCone]));
            texel[kReliefSlopeU] = s[kReliefSlopeU];
            texel[kReliefSlopeV] = s[kReliefSlopeV];
        }
    }
    Image* maps[3] = {&p.ambient, &p.diffuse, &p.specular};
    for (int m = 0; m < 3; ++m) {
        p.info.colour_encoding[size_t(m)] = colourMapEncoding(*maps[m]);
        quantizeImage(*maps[m], p.info.colour_encoding[size_t(m)]);
    }
}

namespace {

// Scales component j's weights by 2^-e and its eigen-ABRDF by 2^e (exact), e chosen so that
// both peak near the geometric mean of their peaks: far from half's overflow and from its
// subnormals alike.
void balanceComponent(Package& p, const PackageLayout& layout, int level, int channel, int j) {
    const int g = layout.group(channel, j), lane = j % kComponentsPerTexel;
    const int s = layout.level_sizes[size_t(level)];
    const glm::ivec2 o = layout.weightTileOrigin(level, g);
    float max_w = 0.0f, max_e = 0.0f;
    for (int y = 0; y < s; ++y)
        for (int x = 0; x < s; ++x)
            max_w = std::max(max_w, std::abs(p.weight.at(o.x + x, o.y + y, lane)));
    for (int view = 0; view < layout.directions; ++view)
        for (int light = 0; light < layout.directions; ++light) {
            const glm::ivec2 t = layout.eigenTexel(level, g, view, light);
            max_e = std::max(max_e, std::abs(p.eigen.at(t.x, t.y, lane)));
        }
    if (max_w == 0.0f || max_e == 0.0f) return;  // a zero product: nothing to balance
    const int e = int(std::floor(0.5 * std::log2(double(max_w) / double(max_e)) + 0.5));
    const double peak = std::sqrt(double(max_w) * double(max_e));
    if (peak * 2.0 > double(kHalfMax))
        throw Error("package: level " + std::to_string(level) + " component " + std::to_string(j) +
                    " of channel " + std::to_string(channel) +
                    " has weights x eigen-ABRDF values up to " + std::to_string(peak * peak) +
                    ", beyond what half storage holds (use btf.storage=float)");
    for (int y = 0; y < s; ++y)
        for (int x = 0; x < s; ++x) {
            float& w = p.weight.at(o.x + x, o.y + y, lane);
            w = roundToHalf(std::ldexp(w, -e));
        }
    for (int view = 0; view < layout.directions; ++view)
        for (int light = 0; light < layout.directions; ++light) {
            const glm::ivec2 t = layout.eigenTexel(level, g, view, light);
            float& v = p.eigen.at(t.x, t.y, lane);
            v = roundToHalf(std::ldexp(v, e));
        }
}

}  // namespace

void compactBtfParts(Package& p) {
    p.info.storage = PackageStorage::Compact;
    const PackageLayout layout = packageLayout(p.info);
    if (layout.groups > 0 && !p.eigen.empty() && !p.weight.empty())
        for (int k = 0; k < layout.levels(); ++k)
            for (int c = 0; c < 3; ++c)
                for (int j = 0; j < layout.components[size_t(c)]; ++j)
                    balanceComponent(p, layout, k, c, j);
    compactIndexMaps(p.info.directionSet(), p.index, p.index_weight);
}

namespace {

// The 8-bit index maps, codes as the GPU's unorm8 textures hold them: the direction indices,
// and weights x 255 rounded so that they sum to 255 exactly (largest remainders).
std::pair<StoredTexels, StoredTexels> buildIndexCodes(const DirectionSet& set) {
    const Image full = set.buildIndexMap(kIndexMapWidth, kIndexMapHeight);
    const size_t count = full.texelCount() * 3;
    std::shared_ptr<uint8_t[]> index(new uint8_t[count]), weight(new uint8_t[count]);
    for (size_t t = 0; t < full.texelCount(); ++t) {
        std::array<int, 3> code{};
        std::array<float, 3> rest{};
        for (int c = 0; c < 3; ++c) {
            index[t * 3 + c] = uint8_t(full.data[t * 6 + c]);
            const float scaled = full.data[t * 6 + 3 + c] * 255.0f;
            code[size_t(c)] = int(std::floor(scaled));
            rest[size_t(c)] = scaled - float(code[size_t(c)]);
        }
        std::array<int, 3> order{0, 1, 2};
        std::sort(order.begin(), order.end(),
                  [&](int a, int b) { return rest[size_t(a)] > rest[size_t(b)]; });
        int missing = 255 - (code[0] + code[1] + code[2]);
        for (int n = 0; n < 3 && missing > 0; ++n, --missing) ++code[size_t(order[size_t(n)])];
        for (int c = 0; c < 3; ++c) weight[t * 3 + c] = uint8_t(code[size_t(c)]);
    }
    const auto texels = [&](std::shared_ptr<uint8_t[]> data) {
        return StoredTexels{PartEncoding::Unorm8, full.width, full.height, 3, std::move(data)};
    };
    return std::make_pair(texels(index), texels(weight));
}

// One set's codes, built on first use. Keyed by the attribute (name and rings), since a set
// outside the named ones is defined by its rings; map nodes never move, so references hold.
const std::pair<StoredTexels, StoredTexels>& indexCodes(const DirectionSet& set) {
    static std::mutex mutex;
    static std::map<std::string, std::pair<StoredTexels, StoredTexels>> cache;
    const std::string key = set.attribute();
    const std::lock_guard<std::mutex> lock(mutex);
    auto it = cache.find(key);
    if (it == cache.end()) it = cache.emplace(key, buildIndexCodes(set)).first;
    return it->second;
}

}  // namespace

void compactIndexMaps(const DirectionSet& set, Image& index, Image& weight) {
    const StoredTexels& i = compactIndexCodes(set);
    const StoredTexels& w = compactIndexWeightCodes(set);
    index = Image(i.width, i.height, 3);
    weight = Image(w.width, w.height, 3);
    for (size_t n = 0; n < index.data.size(); ++n) {
        index.data[n] = float(i.data[n]);
        weight.data[n] = unorm8Value(w.data[n]);
    }
}

const StoredTexels& compactIndexCodes(const DirectionSet& set) {
    return indexCodes(set).first;
}

const StoredTexels& compactIndexWeightCodes(const DirectionSet& set) {
    return indexCodes(set).second;
}

size_t storedChannelBytes(PartEncoding encoding) {
    return encoding == PartEncoding::Half || encoding == PartEncoding::Unorm16 ? 2 : 1;
}

size_t StoredTexels::bytes() const {
    return size_t(width) * size_t(height) * size_t(channels) * storedChannelBytes(encoding);
}

float storedValue(const StoredTexels& texels, size_t i) {
    if (storedChannelBytes(texels.encoding) == 1) {
        const int code = texels.data[i];
        const bool linear =
            texels.encoding == PartEncoding::Unorm8 || (texels.channels == 4 && i % 4 == 3);
        return linear ? unorm8Value(code) : srgb8Value(code);
    }
    uint16_t bits = 0;
    std::memcpy(&bits, &texels.data[i * 2], 2);
    if (texels.encoding == PartEncoding::Unorm16) return unorm16Value(bits);
    Imath::half h;
    h.setBits(bits);
    return float(h);
}

int halfBitsToCode(uint16_t bits) {
    static const std::array<int16_t, 65536> table = [] {
        std::array<int16_t, 65536> t;
        t.fill(-1);
        for (int k = 0; k < 256; ++k) t[Imath::half(float(k)).bits()] = int16_t(k);
        t[0x8000] = 0;  // -0 reads as code 0, as the float decoding takes it
        return t;
    }();
    return table[bits];
}

}  // namespace btf
