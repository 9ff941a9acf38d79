// Natural-looking generators: cobblestones (thesis "Stones"), terrain after the British
// Isles (thesis "British Isles") and the wood grain of the "Objects" surface (thesis 5.2).
#include "core/generators_internal.h"

#include <array>
#include <vector>

namespace btf::gen {

namespace {

using Rgb = std::array<double, 3>;

Rgb mix(const Rgb& a, const Rgb& b, double t) {
    return {lerp(a[0], b[0], t), lerp(a[1], b[1], t), lerp(a[2], b[2], t)};
}

void store(Image& image, int i, int j, const Rgb& c, double alpha) {
    float* t = image.texel(i, j);
    for (int k = 0; k < 3; ++k) t[k] = float(std::max(c[size_t(k)], 0.0));
    t[3] = float(alpha);
}

// Divides by the maximum so the tallest sample is exactly 1 (the generators' heights are
// >= 0 by construction; an all-zero field stays zero rather than dividing by zero).
void normaliseHeights(Image& image) {
    float top = 0.0f;
    for (float h : image.data) top = std::max(top, h);
    if (top <= 0.0f) return;
    for (float& h : image.data) h = std::clamp(h / top, 0.0f, 1.0f);
}

// Feature point (in cell units, inside its cell) and top height of every stone of an n x n
// grid.
std::vector<std::array<double, 3>> stoneCells(int n, double jitter, double variation, uint64_t s) {
    std::vector<std::array<double, 3>> cells(size_t(n) * size_t(n));
    for (int cy = 0; cy < n; ++cy)
        for (int cx = 0; cx < n; ++cx) {
            auto& c = cells[size_t(cy) * size_t(n) + size_t(cx)];
            c[0] = 0.5 + jitter * (hashUnit(s, cx, cy, 1) - 0.5);
            c[1] = 0.5 + jitter * (hashUnit(s, cx, cy, 2) - 0.5);
            c[2] = 1.0 - variation * hashUnit(s, cx, cy, 3);
        }
    return cells;
}

// Labels the stones: 4-connected flood fill of the samples above moss_level (wrapping across
// the borders when tiled, so a stone cut by the seam keeps one tint); -1 for moss.
std::vector<int> labelStones(const Image& height, double moss_level, bool tiled) {
    const int w = height.width, h = height.height;
    std::vector<int> label(size_t(w) * size_t(h), -1);
    std::vector<int> stack;
    int labels = 0;
    for (int start = 0; start < w * h; ++start) {
        if (label[size_t(start)] >= 0 || height.data[size_t(start)] <= moss_level) continue;
        label[size_t(start)] = labels;
        stack.push_back(start);
        while (!stack.empty()) {
            const int k = stack.back();
            stack.pop_back();
            const int x = k % w, y = k / w;
            const int nx[4] = {x - 1, x + 1, x, x};
            const int ny[4] = {y, y, y - 1, y + 1};
            for (int m = 0; m < 4; ++m) {
                int ax = nx[m], ay = ny[m];
                if (tiled) {
                    ax = wrapIndex(ax, w);
                    ay = wrapIndex(ay, h);
                } else if (ax < 0 || ay < 0 || ax >= w || ay >= h) {
                    continue;
                }
                const int q = ay * w + ax;
                if (label[size_t(q)] >= 0 || height.data[size_t(q)] <= moss_level) continue;
                label[size_t(q)] = labels;
                stack.push_back(q);
            }
        }
        ++labels;
    }
    return label;
}

}  // namespace

// Cobblestones on a jittered grid of `stones` x `stones` cells (a Voronoi diagram, periodic
// over the unit square). Each stone rises from the gap with a quarter-circle shoulder of
// width `roundness`, bulges towards its centre (`dome`) up to its own top height and
// carries low-amplitude noise, so no part of a stone is flat (the thesis's Stones has "no flat
// regions", which is why its mean ABRDF shows back-reflection but little mirror reflection).
Image runStones(const GeneratorInput& in) {
    const int n = integer(in, "stones");
    const double jitter = num(in, "jitter"), gap = num(in, "gap");
    const double roundness = num(in, "roundness"), variation = num(in, "variation");
    const double bumps = num(in, "bumps"), dome = num(in, "dome");
    const uint64_t s = seed(in);

    const std::vector<std::array<double, 3>> cells = stoneCells(n, jitter, variation, s);
    auto feature = [&](int64_t cx, int64_t cy, double& fx, double& fy) -> const auto& {
        const auto& c = cells[size_t(wrapIndex(cy, n)) * size_t(n) + size_t(wrapIndex(cx, n))];
        fx = double(cx) + c[0];
        fy = double(cy) + c[1];
        return c;
    };

    Image image(in.width, in.height, 1);
    forEachRow(in.height, [&](int j) {
        for (int i = 0; i < in.width; ++i) {
            const double u = gridU(i, in.width, in.tiled), v = gridV(j, in.height, in.tiled);
            const double px = u * n, py = v * n;
            const int64_t cx = int64_t(std::floor(px)), cy = int64_t(std::floor(py));
            // Nearest feature point: the stone this sample belongs to.
            double best = 1e30, f1x = 0, f1y = 0, top = 1;
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx) {
                    double fx, fy;
                    const auto& c = feature(cx + dx, cy + dy, fx, fy);
                    const double d2 = (fx - px) * (fx - px) + (fy - py) * (fy - py);
                    if (d2 < best) best = d2, f1x = fx, f1y = fy, top = c[2];
                }
            // Distance to the stone's border: the nearest bisector with a neighbour. 5 x 5
            // cells cover every neighbour that can share a border when jitter <= 1.
            double edge = 1e30;
            for (int dy = -2; dy <= 2; ++dy)
                for (int dx = -2; dx <= 2; ++dx) {
                    double fx, fy;
                    feature(cx + dx, cy + dy, fx, fy);
                    const double ex = fx - f1x, ey = fy - f1y;
                    const double len = std::sqrt(ex * ex + ey * ey);
                    if (len < 1e-9) continue;  // the stone's own point
                    const double mx = 0.5 * (fx + f1x), my = 0.5 * (fy + f1y);
                    edge = std::min(edge, ((mx - px) * ex + (my - py) * ey) / len);
                }
            const double t = std::clamp((edge - gap) / roundness, 0.0, 1.0);
            const double shoulder = std::sqrt(std::max(0.0, 1.0 - (1.0 - t) * (1.0 - t)));
            // A smooth bulge about the stone's centre: the edge distance alone has creases
            // along the cell's medial axis and would make faceted, pyramid-like stones.
            const double r = std::min(std::sqrt(best) / 0.75, 1.0);
            const double bulge = 1.0 - dome + dome * (1.0 - r * r);
            const double noise = 0.5 + 0.5 * fbm(u, v, 4 * n, 4, 0.5, s ^ 0x5701u);
            // Stone surface plus a little relief in the gaps (soil and moss).
            const double h = shoulder * bulge * top * (1.0 - bumps + bumps * noise) +
                             (1.0 - shoulder) * 0.04 * noise;
            image.at(i, j) = float(std::max(h, 0.0));
        }
    });
    normaliseHeights(image);
    return image;
}

// Colours the height map: connected regions above moss_level are stones (each one its own
// tint between red and reddish brown), everything lower is green moss. Reading the height
// map keeps the colours on the stones whatever seed or file made them.
Image runStonesAlbedo(const GeneratorInput& in) {
    const Image& height = *in.height_map;
    const int w = in.width, h = in.height;
    const double moss_level = num(in, "moss_level"), variation = num(in, "variation");
    const double sigma_stone = num(in, "sigma_stone"), sigma_moss = num(in, "sigma_moss");
    const uint64_t s = seed(in);

    const std::vector<int> label = labelStones(height, moss_level, in.tiled);
    const Rgb red{0.45, 0.08, 0.05}, brown{0.36, 0.14, 0.07}, moss{0.10, 0.30, 0.06};
    Image image(w, h, 4);
    forEachRow(h, [&](int j) {
        for (int i = 0; i < w; ++i) {
            const double u = gridU(i, w, in.tiled), v = gridV(j, h, in.tiled);
            const double hij = height.at(i, j);
            const int l = label[size_t(j) * size_t(w) + size_t(i)];
            Rgb stone = red;
            if (l >= 0) {
                stone = mix(red, brown, hashUnit(s, l, 0, 11));
                const double brightness = 1.0 + variation * (hashUnit(s, l, 0, 12) - 0.5);
                for (auto& c : stone) c *= brightness;
            }
            const double mottle = 1.0 + 0.08 * fbm(u, v, 32, 3, 0.5, s ^ 0xa1u);
            const double moss_mottle = 1.0 + 0.2 * fbm(u, v, 48, 3, 0.5, s ^ 0xa2u);
            Rgb green = moss;
            for (auto& c : stone) c *= mottle;
            for (auto& c : green) c *= moss_mottle;
            // Blend just above the threshold: pure moss at moss_level, so every labelled
            // sample is mostly stone and every unlabelled one is moss.
            const double wgt = l >= 0 ? smoothstep(moss_level, moss_level + 0.05, hij) : 0.0;
            store(image, i, j, mix(green, stone, wgt), lerp(sigma_moss, sigma_stone, wgt));
        }
    });
    return image;
}

namespace {

struct Ellipse {
    double cx, cy, rx, ry, angle;
};
// Two land masses placed like Great Britain (tall, east) and Ireland (rounder, west).
constexpr std::array<Ellipse, 2> kLandMasses{
    {{0.62, 0.50, 0.15, 0.40, 0.25}, {0.30, 0.42, 0.12, 0.17, -0.30}}};

double wrapDelta(double d, bool tiled) {
    return tiled ? d - std::round(d) : d;
}

}  // namespace

// Terrain: smooth land masses plus fractal noise, cut at sea_level. Everything below the
// sea is set to exactly 0 (flat water); the land rises from the coast, with ridged noise
// mountains that grow towards the north (v = 1), like the Scottish highlands.
Image runIslands(const GeneratorInput& in) {
    const double sea_level = num(in, "sea_level"), coast = num(in, "coast");
    const int frequency = integer(in, "frequency"), octaves = integer(in, "octaves");
    const double persistence = num(in, "persistence"), mountains = num(in, "mountains");
    const double warp = num(in, "warp");
    const uint64_t s = seed(in);
    Image image(in.width, in.height, 1);
    for (int j = 0; j < in.height; ++j)
        for (int i = 0; i < in.width; ++i) {
            const double u = gridU(i, in.width, in.tiled), v = gridV(j, in.height, in.tiled);
            // Domain warping bends the ellipses into ragged coasts with bays and headlands.
            const double wu = u + warp * fbm(u, v, frequency, 4, 0.5, s ^ 0x3au);
            const double wv = v + warp * fbm(u, v, frequency, 4, 0.5, s ^ 0x3bu);
            double mask = 0.0;
            for (const Ellipse& e : kLandMasses) {
                const double dx = wrapDelta(wu - e.cx, in.tiled),
                             dy = wrapDelta(wv - e.cy, in.tiled);
                const double c = std::cos(e.angle), sn = std::sin(e.angle);
                const double x = (c * dx + sn * dy) / e.rx, y = (-sn * dx + c * dy) / e.ry;
                mask = std::max(mask, 1.0 - std::sqrt(x * x + y * y));
            }
            const double land =
                mask + coast * fbm(u, v, 2 * frequency, octaves, persistence, s) - sea_level;
            if (land <= 0.0) continue;  // water: exactly height 0
            double ridge = 0.0, amplitude = 1.0, total = 0.0;
            for (int o = 0, p = 2 * frequency; o < 4; ++o, p *= 2) {
                const double r = 1.0 - std::abs(gradientNoise(u * p, v * p, p, s ^ (0x1du + o)));
                ridge += amplitude * r * r;
                total += amplitude;
                amplitude *= 0.5;
            }
            ridge /= total;
            // Low rolling land near the coast, ridged highlands inland, more in the north.
            const double lowland = 0.15 * smoothstep(0.0, 0.2, land) + 0.3 * land;
            const double north = 0.3 + 0.7 * smoothstep(0.3, 0.9, v);
            const double highlands =
                mountains * ridge * ridge * smoothstep(0.05, 0.4, land) * north;
            image.at(i, j) = float(lowland + highlands);
        }
    normaliseHeights(image);
    return image;
}

// Land colours by elevation: sand at the coast, green lowland, brown highland, grey rock;
// dark water at or below sea_level. Oren-Nayar sigma: rough land, smooth water.
Image runIslandsAlbedo(const GeneratorInput& in) {
    const Image& height = *in.height_map;
    const double sea_level = num(in, "sea_level"), beach = num(in, "beach");
    const double sigma_land = num(in, "sigma_land"), sigma_water = num(in, "sigma_water");
    const uint64_t s = seed(in);
    const Rgb water{0.02, 0.05, 0.09}, sand{0.55, 0.50, 0.36}, lowland{0.14, 0.32, 0.08},
        meadow{0.24, 0.36, 0.12}, highland{0.36, 0.28, 0.17}, rock{0.46, 0.44, 0.42};
    Image image(in.width, in.height, 4);
    for (int j = 0; j < in.height; ++j)
        for (int i = 0; i < in.width; ++i) {
            const double hij = height.at(i, j);
            if (hij <= sea_level) {
                store(image, i, j, water, sigma_water);
                continue;
            }
            // Elevation above the sea, 0 at the coast, 1 at the top of the volume.
            const double e = (hij - sea_level) / std::max(1.0 - sea_level, 1e-6);
            Rgb c = mix(lowland, meadow, smoothstep(0.0, 0.4, e));
            c = mix(c, highland, smoothstep(0.35, 0.7, e));
            c = mix(c, rock, smoothstep(0.7, 0.9, e));
            c = mix(sand, c, smoothstep(beach, 2.0 * beach + 1e-6, hij - sea_level));
            const double u = gridU(i, in.width, in.tiled), v = gridV(j, in.height, in.tiled);
            const double variation = 1.0 + 0.12 * fbm(u, v, 16, 4, 0.5, s ^ 0x15u);
            for (auto& x : c) x *= variation;
            store(image, i, j, c, sigma_land);
        }
    return image;
}

// Specular parameters from the land mask: glossy water, (by default) no specular land.
Image runIslandsSpecular(const GeneratorInput& in) {
    const Image& height = *in.height_map;
    const double sea_level = num(in, "sea_level");
    const Rgb water_ks{num(in, "water_ks"), num(in, "water_ks"), num(in, "water_ks")};
    const Rgb land_ks{num(in, "land_ks"), num(in, "land_ks"), num(in, "land_ks")};
    const double water_a = num(in, "water_a"), land_a = num(in, "land_a");
    Image image(in.width, in.height, 4);
    for (int j = 0; j < in.height; ++j)
        for (int i = 0; i < in.width; ++i) {
            const bool water = height.at(i, j) <= sea_level;
            store(image, i, j, water ? water_ks : land_ks, water ? water_a : land_a);
        }
    return image;
}

// Light wood: growth rings across v, bent by noise, slightly darker than the wood between.
Image runWood(const GeneratorInput& in) {
    const double rings = num(in, "rings"), contrast = num(in, "contrast"), warp = num(in, "warp");
    const double sigma = num(in, "sigma");
    const uint64_t s = seed(in);
    const Rgb wood{0.66, 0.48, 0.30};
    Image image(in.width, in.height, 4);
    for (int j = 0; j < in.height; ++j)
        for (int i = 0; i < in.width; ++i) {
            const double u = gridU(i, in.width, in.tiled), v = gridV(j, in.height, in.tiled);
            const double t = rings * v + warp * fbm(u, v, 2, 4, 0.5, s);
            // Thin dark latewood bands: a sharpened cosine.
            const double band = std::pow(0.5 - 0.5 * std::cos(2.0 * 3.14159265358979 * t), 3.0);
            const double grain = 1.0 + 0.04 * fbm(u, v, 64, 2, 0.5, s ^ 0x77u);
            Rgb c = wood;
            for (auto& x : c) x *= (1.0 - contrast * band) * grain;
            store(image, i, j, c, sigma);
        }
    return image;
}

}  // namespace btf::gen
