// Generator registry, parameter checking, noise, and the analytic generators (plane,
// V-grooves, noise). The thesis surfaces live in generators_natural.cpp (stones, islands,
// wood) and generators_shapes.cpp (objects, text).
#include "core/error.h"
#include "core/generators_internal.h"
#include "core/math.h"

#include <array>
#include <cstdio>

namespace btf {
namespace gen {

namespace {

// 16 evenly spaced unit gradients: a table lookup instead of a sin/cos per lattice corner.
const std::array<std::array<double, 2>, 16>& gradientTable() {
    static const std::array<std::array<double, 2>, 16> table = [] {
        std::array<std::array<double, 2>, 16> t{};
        for (int k = 0; k < 16; ++k) {
            const double a = 2.0 * 3.14159265358979323846 * (k + 0.5) / 16.0;
            t[size_t(k)] = {std::cos(a), std::sin(a)};
        }
        return t;
    }();
    return table;
}

double fade(double t) {
    return t * t * t * (t * (t * 6.0 - 15.0) + 10.0);
}

}  // namespace

double gradientNoise(double x, double y, int period, uint64_t seed) {
    const double fx0 = std::floor(x), fy0 = std::floor(y);
    const int64_t ix = int64_t(fx0), iy = int64_t(fy0);
    const double fx = x - fx0, fy = y - fy0;
    const auto& table = gradientTable();
    auto corner = [&](int64_t a, int64_t b, double dx, double dy) {
        const uint64_t h = hashInts(seed, wrapIndex(a, period), wrapIndex(b, period), 0x51);
        const auto& g = table[size_t(h & 15u)];
        return g[0] * dx + g[1] * dy;
    };
    const double n00 = corner(ix, iy, fx, fy);
    const double n10 = corner(ix + 1, iy, fx - 1.0, fy);
    const double n01 = corner(ix, iy + 1, fx, fy - 1.0);
    const double n11 = corner(ix + 1, iy + 1, fx - 1.0, fy - 1.0);
    const double sx = fade(fx), sy = fade(fy);
    // 2D gradient noise with unit gradients peaks at sqrt(1/2); scale to about [-1, 1].
    return std::sqrt(2.0) * lerp(lerp(n00, n10, sx), lerp(n01, n11, sx), sy);
}

double fbm(double u, double v, int period, int octaves, double persistence, uint64_t seed) {
    double sum = 0.0, amplitude = 1.0, total = 0.0;
    int p = period;
    for (int o = 0; o < octaves; ++o) {
        sum += amplitude * gradientNoise(u * p, v * p, p, seed + uint64_t(o) * 0x9e37u);
        total += amplitude;
        amplitude *= persistence;
        p *= 2;
    }
    return total > 0.0 ? sum / total : 0.0;  // persistence 0 still leaves the first octave
}

Image runPlane(const GeneratorInput& in) {
    return Image(in.width, in.height, 1, float(num(in, "level")));
}

// Symmetric V-grooves running along v: h(u) = |1 - 2 frac(grooves * u)|, ridges (h = 1) at
// u = k / grooves, valleys (h = 0) halfway between. The walls rise by `depth` over half a
// period, so their angle from the base plane is atan(2 * depth * grooves).
Image runVGroove(const GeneratorInput& in) {
    const double grooves = num(in, "grooves");
    Image image(in.width, in.height, 1);
    for (int i = 0; i < in.width; ++i) {
        const double t = grooves * gridU(i, in.width, in.tiled);
        const float h = float(std::abs(1.0 - 2.0 * (t - std::floor(t))));
        for (int j = 0; j < in.height; ++j) image.at(i, j) = h;
    }
    return image;
}

Image runNoise(const GeneratorInput& in) {
    const int frequency = integer(in, "frequency"), octaves = integer(in, "octaves");
    const double persistence = num(in, "persistence");
    Image image(in.width, in.height, 1);
    for (int j = 0; j < in.height; ++j)
        for (int i = 0; i < in.width; ++i) {
            const double n = fbm(gridU(i, in.width, in.tiled), gridV(j, in.height, in.tiled),
                                 frequency, octaves, persistence, seed(in));
            image.at(i, j) = float(std::clamp(0.5 + 0.5 * n, 0.0, 1.0));
        }
    return image;
}

}  // namespace gen

namespace {

using P = GeneratorParamType;
constexpr double kHalfPi = 1.5707963267948966;
constexpr double kMaxSeed = 4294967295.0;

GeneratorParam seedParam() {
    return {"seed", P::Integer, 0, 0, kMaxSeed, "random seed; same seed, same texture"};
}
GeneratorParam sigmaParam(const char* name, double value, const char* what) {
    return {name, P::Number, value,
            0,    kHalfPi,   std::string("Oren-Nayar sigma (radians, alpha channel) of ") + what};
}

// The analytic height fields (tests) and noise.
std::vector<GeneratorInfo> analyticGenerators() {
    return {
        {"plane",
         "flat height field at `level` (analytic tests)",
         1,
         false,
         {{"level", P::Number, 0.0, 0, 1, "height of the plane"}},
         gen::runPlane},
        {"vgroove",
         "symmetric V-grooves along v, ridges at u = k / grooves; wall angle from the base "
         "plane = atan(2 * depth * grooves); exact on the mesh when (W - 1) (W if tiled) is a "
         "multiple of 2 * grooves",
         1,
         false,
         {{"grooves", P::Integer, 4, 1, 4096, "number of grooves across u"}},
         gen::runVGroove},
        {"noise",
         "fractal gradient noise in [0, 1]",
         1,
         false,
         {seedParam(),
          {"frequency", P::Integer, 4, 1, 256, "noise cells across the square (first octave)"},
          {"octaves", P::Integer, 5, 1, 12, "noise layers"},
          {"persistence", P::Number, 0.5, 0, 1, "amplitude ratio between layers"}},
         gen::runNoise},
    };
}

// Cobblestones and islands, each with the colour maps that read its height map.
std::vector<GeneratorInfo> stoneAndIslandGenerators() {
    return {
        {"stones",
         "cobblestones: rounded stones in a jittered grid, gaps at height 0",
         1,
         false,
         {seedParam(),
          {"stones", P::Integer, 8, 1, 256, "stones across the square"},
          {"jitter", P::Number, 0.8, 0, 1, "randomness of the stone centres"},
          {"gap", P::Number, 0.05, 0, 0.5, "half-width of the gaps (in stone sizes)"},
          {"roundness", P::Number, 0.2, 0.01, 1, "width of the rounded shoulder (stone sizes)"},
          {"dome", P::Number, 0.35, 0, 1, "bulge of the stone tops towards their centres"},
          {"variation", P::Number, 0.25, 0, 1, "per-stone height variation"},
          {"bumps", P::Number, 0.08, 0, 1, "noise amplitude on the stones"}},
         gen::runStones},
        {"stones-albedo",
         "RGBA for stones: red and reddish-brown stones (tint per stone), green moss where the "
         "height is below moss_level; reads the height map",
         4,
         true,
         {seedParam(),
          {"moss_level", P::Number, 0.15, 0, 1, "heights below this are moss"},
          {"variation", P::Number, 0.3, 0, 1, "per-stone brightness and hue variation"},
          sigmaParam("sigma_stone", 0.3, "the stones"),
          sigmaParam("sigma_moss", 0.6, "the moss")},
         gen::runStonesAlbedo},
        {"islands",
         "terrain after the British Isles: a large and a smaller island with noisy coasts and "
         "northern highlands; the sea is flat at height 0",
         1,
         false,
         {seedParam(),
          {"sea_level", P::Number, 0.2, 0, 2, "terrain level of the coast (higher = less land)"},
          {"coast", P::Number, 0.3, 0, 2, "noise amplitude shaping the coasts"},
          {"warp", P::Number, 0.06, 0, 1, "domain warp of the land masses (bays, headlands)"},
          {"frequency", P::Integer, 4, 1, 64, "noise cells across the square (first octave)"},
          {"octaves", P::Integer, 6, 1, 12, "noise layers"},
          {"persistence", P::Number, 0.5, 0, 1, "amplitude ratio between layers"},
          {"mountains", P::Number, 0.8, 0, 4, "height of the ridged highlands"}},
         gen::runIslands},
        {"islands-albedo",
         "RGBA for islands: dark water (height <= sea_level), sand, green lowland, brown "
         "highland, grey rock; reads the height map",
         4,
         true,
         {seedParam(),
          {"sea_level", P::Number, 0.0, 0, 1, "heights at or below this are water"},
          {"beach", P::Number, 0.015, 0, 1, "height band of sand above the sea"},
          sigmaParam("sigma_land", 0.5, "the land"),
          sigmaParam("sigma_water", 0.0, "the water")},
         gen::runIslandsAlbedo},
        {"islands-specular",
         "RGBA for islands: grey ks/F0 and A (Blinn-Phong s or Beckmann m) of water and land; "
         "reads the height map",
         4,
         true,
         {{"sea_level", P::Number, 0.0, 0, 1, "heights at or below this are water"},
          {"water_ks", P::Number, 0.5, 0, 1000, "specular colour of the water"},
          {"water_a", P::Number, 100.0, 0, 1e4, "A of the water (s or m)"},
          {"land_ks", P::Number, 0.0, 0, 1000, "specular colour of the land"},
          {"land_a", P::Number, 1.0, 0, 1e4, "A of the land (s or m)"}},
         gen::runIslandsSpecular},
    };
}

// Wood, placed objects and raised text.
std::vector<GeneratorInfo> objectGenerators() {
    return {
        {"wood",
         "RGBA light wood with slightly darker growth rings along u",
         4,
         false,
         {seedParam(),
          {"rings", P::Number, 10.0, 0, 256,
           "rings across v (an integer keeps tiled maps seamless)"},
          {"contrast", P::Number, 0.2, 0, 1, "darkening of the rings"},
          {"warp", P::Number, 0.3, 0, 4, "noise bending the rings (in rings)"},
          sigmaParam("sigma", 0.0, "the wood")},
         gen::runWood},
        {"objects",
         "boxes, cylinders and pyramids with vertical walls on a flat plane at height 0, "
         "placed without overlap",
         1,
         false,
         {seedParam(),
          {"count", P::Integer, 12, 0, 256, "objects to place (fewer if they do not fit)"},
          {"min_size", P::Number, 0.08, 0.01, 1, "smallest object side (fraction of the square)"},
          {"max_size", P::Number, 0.2, 0.01, 1, "largest object side"},
          {"min_height", P::Number, 0.4, 0, 1, "lowest object top"},
          {"max_height", P::Number, 1.0, 0, 1, "highest object top"},
          {"spacing", P::Number, 0.03, 0, 1, "free space between objects"}},
         gen::runObjects},
        {"text",
         "raised text (height 1) on a plane (height 0) in a built-in 5x7 pixel font: A-Z, 0-9, "
         "space and . , ! ? - : ; \\n starts a new line; centred",
         1,
         false,
         {{"text", P::String, "ROUGH", 0, 0, "the text (lower case is drawn as upper case)",
           gen::textProblem},
          {"margin", P::Number, 0.08, 0, 0.45, "free border (fraction of the square)"}},
         gen::runText},
        {"text-albedo",
         "grey RGBA for text: `text` grey where the height is above threshold, else `plane` "
         "grey (R = G = B, so Cb = Cr = 0); reads the height map",
         4,
         true,
         {{"plane", P::Number, 0.35, 0, 1, "albedo of the plane"},
          {"text", P::Number, 0.85, 0, 1, "albedo of the letters"},
          {"threshold", P::Number, 0.5, 0, 1, "height separating letters from plane"},
          sigmaParam("sigma", 0.0, "the surface")},
         gen::runTextAlbedo},
    };
}

// In the order messages list them.
std::vector<GeneratorInfo> makeList() {
    std::vector<GeneratorInfo> list;
    for (auto group : {analyticGenerators, stoneAndIslandGenerators, objectGenerators})
        for (GeneratorInfo& g : group()) list.push_back(std::move(g));
    return list;
}

std::string formatNumber(double x) {
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%.10g", x);
    return buffer;
}

}  // namespace

const std::vector<GeneratorInfo>& generatorList() {
    static const std::vector<GeneratorInfo> list = makeList();
    return list;
}

const GeneratorInfo* findGenerator(const std::string& name) {
    for (const auto& info : generatorList())
        if (info.name == name) return &info;
    return nullptr;
}

nlohmann::json completeGeneratorParams(const GeneratorInfo& info, const nlohmann::json& given,
                                       const std::string& key) {
    if (!given.is_object()) throw Error(key + ": generator parameters must be an object");
    for (const auto& item : given.items()) {
        bool known = false;
        for (const auto& p : info.params) known = known || p.name == item.key();
        if (known) continue;
        std::string names = "generator, size";
        for (const auto& p : info.params) names += ", " + p.name;
        throw Error("unknown key '" + key + "." + item.key() + "' of generator '" + info.name +
                    "' (known: " + names + ")");
    }
    nlohmann::json out = nlohmann::json::object();
    for (const auto& p : info.params) {
        const std::string name = key + "." + p.name;
        if (!given.contains(p.name)) {
            out[p.name] = p.default_value;
            continue;
        }
        const nlohmann::json& value = given.at(p.name);
        const std::string range = "[" + formatNumber(p.min) + ", " + formatNumber(p.max) + "]";
        if (p.type == P::String) {
            if (!value.is_string()) throw Error(name + ": expected a string, got " + value.dump());
            if (p.check) {
                const std::string problem = p.check(value.get<std::string>());
                if (!problem.empty()) throw Error(name + ": " + problem);
            }
            out[p.name] = value;
            continue;
        }
        const bool integral =
            value.is_number_integer() ||
            (value.is_number_float() && std::floor(value.get<double>()) == value.get<double>());
        if (!value.is_number() || (p.type == P::Integer && !integral)) {
            throw Error(name + ": expected " +
                        (p.type == P::Integer ? "an integer" : std::string("a number")) + " in " +
                        range + ", got " + value.dump());
        }
        const double x = value.get<double>();
        if (!(x >= p.min && x <= p.max))
            throw Error(name + ": " + value.dump() + " is outside " + range);
        if (p.type == P::Integer)
            out[p.name] = uint64_t(x);  // every integer range here starts at >= 0
        else
            out[p.name] = x;
    }
    return out;
}

Image generateTexture(const std::string& name, const nlohmann::json& params, int width, int height,
                      bool tiled, const Image* height_map) {
    const GeneratorInfo* info = findGenerator(name);
    if (!info) throw Error("unknown generator '" + name + "'");
    if (width < 1 || height < 1) throw Error("generator '" + name + "': empty size");
    if (info->needs_height && (!height_map || height_map->width != width ||
                               height_map->height != height || height_map->channels != 1)) {
        throw Error("generator '" + name + "' needs a 1-channel " + std::to_string(width) + "x" +
                    std::to_string(height) + " height map");
    }
    GeneratorInput input;
    input.width = width;
    input.height = height;
    input.tiled = tiled;
    input.height_map = info->needs_height ? height_map : nullptr;
    input.params = completeGeneratorParams(*info, params, name);
    return info->run(input);
}

}  // namespace btf
