#include "bench/eval/filtering.h"

#include "core/atomic_file.h"
#include "core/degrees.h"
#include "core/directions.h"
#include "core/error.h"
#include "core/log.h"
#include "core/math.h"
#include "runtime/headless.h"
#include "runtime/textures.h"
#include "synth/trace.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>

namespace btf {
namespace {

using nlohmann::json;

constexpr FilterMethod kMethods[kFilterMethodCount] = {
    FilterMethod::Btf, FilterMethod::ReliefMipmap, FilterMethod::ReliefNone};

// Display colours of the PNG strips: empty pixels dark magenta (a grey would look like a
// shadowed pixel: the ambient term alone is about that dark), gaps mid grey.
constexpr float kEmpty[3] = {0.35f, 0.0f, 0.35f};
constexpr float kGapGrey = 0.5f;

// Linear to sRGB, for display only.
float srgb(float linear) {
    if (!(linear > 0.0f)) return 0.0f;  // negative, zero or NaN: black
    const float x = std::min(linear, 1.0f);
    return x <= 0.0031308f ? 12.92f * x : 1.055f * std::pow(x, 1.0f / 2.4f) - 0.055f;
}

std::string formatDegrees(float value) {
    char s[32];
    std::snprintf(s, sizeof(s), "%g", double(value));
    return s;
}

// One strip: a row per lod, the truth and the three methods side by side, each N x N image
// upscaled (nearest) to panel x panel; a pixel covered a fraction c shows c x its sRGB
// colour over the empty colour.
Image pairStrip(const std::vector<std::array<Image, kFilterMethodCount + 1>>& rows, int panel) {
    const int gap = 2, columns = kFilterMethodCount + 1;
    const int rows_n = int(rows.size());
    Image out(columns * panel + (columns - 1) * gap, rows_n * panel + (rows_n - 1) * gap, 3,
              kGapGrey);
    for (int r = 0; r < rows_n; ++r)
        for (int p = 0; p < columns; ++p) {
            const Image& src = rows[size_t(r)][size_t(p)];
            const int x0 = p * (panel + gap), y0 = r * (panel + gap);
            for (int y = 0; y < panel; ++y)
                for (int x = 0; x < panel; ++x) {
                    const int sx = std::min(x * src.width / panel, src.width - 1);
                    const int sy = std::min(y * src.height / panel, src.height - 1);
                    const float c = std::clamp(src.at(sx, sy, 3), 0.0f, 1.0f);
                    for (int k = 0; k < 3; ++k)
                        out.at(x0 + x, y0 + y, k) =
                            c * srgb(src.at(sx, sy, k)) + (1.0f - c) * kEmpty[k];
                }
        }
    return out;
}

json errorJson(const FilterError& e) {
    return {{"mse", e.mse},
            {"mse_premultiplied", e.mse_premultiplied},
            {"interior_pixels", e.interior_pixels},
            {"interior_missed", e.interior_missed},
            {"covered_pixels", e.covered_pixels}};
}

// The index of `d` in the direction set, or -1 when it is not one of them: within
// acos(1 - 1e-6) = 0.08 degrees (degrees on the command line carry no more; a float cosine
// cannot resolve much less).
int setIndex(const Direction& d) {
    const int index = nearestDirection(d.theta, d.phi);
    return glm::dot(direction(index).vector(), d.vector()) > 1.0f - 1e-6f ? index : -1;
}

// The level-`lod` image (R >> lod across) of a nearest-upsampled R x R reconstruction: its
// pixel (x, y) is level lod's texel (x, y) (core/package.h reconstructImage).
Image levelImage(const Image& full, int lod) {
    const int n = full.width >> lod;
    Image out(n, n, full.channels);
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x)
            for (int c = 0; c < full.channels; ++c)
                out.at(x, y, c) = full.at(x << lod, y << lod, c);
    return out;
}

// RGB(A) as RGBA with coverage 1: for interior errors only, where the truth decides which
// pixels count.
Image opaque(const Image& in) {
    Image out(in.width, in.height, 4, 1.0f);
    for (int y = 0; y < in.height; ++y)
        for (int x = 0; x < in.width; ++x)
            for (int c = 0; c < 3; ++c) out.at(x, y, c) = in.at(x, y, c);
    return out;
}

}  // namespace

const char* filterMethodName(FilterMethod m) {
    switch (m) {
        case FilterMethod::Btf:
            return "btf";
        case FilterMethod::ReliefMipmap:
            return "relief-mipmap";
        case FilterMethod::ReliefNone:
            return "relief-none";
    }
    return "btf";
}

std::vector<ViewLightPair> filteringPairs() {
    // Directions of the set have phi steps of 60, 30, 20, 18 and 15 degrees on the rings 17
    // .. 85. The first five pairs are in the set: a nadir view under an oblique light, a view
    // near nadir under a light at the horizon, off-nadir views with the light opposite,
    // beside and low. The last two lie between rings and steps (the 3 x 3 direction blend).
    std::vector<ViewLightPair> pairs;
    pairs.push_back({0, 0, 34, 60});
    pairs.push_back({17, 60, 85, 195});
    pairs.push_back({34, 30, 51, 200});
    pairs.push_back({51, 100, 68, 216});
    pairs.push_back({51, 260, 85, 60});
    pairs.push_back({25, 45, 60, 200});
    pairs.push_back({42, 300, 78, 130});
    return pairs;
}

Image boxFilterByCoverage(const Image& image, int factor) {
    requireRgba(image, "filtering: the input");
    if (factor < 1 || image.width % factor || image.height % factor)
        throw Error("filtering: " + std::to_string(image.width) + "x" +
                    std::to_string(image.height) + " is not a multiple of " +
                    std::to_string(factor));
    Image out(image.width / factor, image.height / factor, 4);
    for (int y = 0; y < out.height; ++y)
        for (int x = 0; x < out.width; ++x) {
            double rgb[3] = {0, 0, 0}, coverage = 0;
            for (int sy = 0; sy < factor; ++sy)
                for (int sx = 0; sx < factor; ++sx) {
                    const float* t = image.texel(x * factor + sx, y * factor + sy);
                    const double c = std::clamp(double(t[3]), 0.0, 1.0);
                    coverage += c;
                    for (int k = 0; k < 3; ++k) rgb[k] += c * double(t[k]);
                }
            float* o = out.texel(x, y);
            // nothing covered: radiance 0, as the tracer leaves an empty pixel
            for (int k = 0; k < 3; ++k) o[k] = coverage > 0 ? float(rgb[k] / coverage) : 0.0f;
            o[3] = float(coverage / double(factor * factor));
        }
    return out;
}

FilterError filterError(const Image& method, const Image& truth) {
    requireRgba(method, "filtering: the method");
    requireRgba(truth, "filtering: the truth");
    if (method.width != truth.width || method.height != truth.height)
        throw Error("filtering: method and truth images differ in size");
    FilterError e;
    double interior_sum = 0, premultiplied_sum = 0;
    for (int y = 0; y < truth.height; ++y)
        for (int x = 0; x < truth.width; ++x) {
            const float* m = method.texel(x, y);
            const float* t = truth.texel(x, y);
            const bool m_covered = m[3] > 0.5f;  // the GL renderers write 0 or 1
            const double t_coverage = std::clamp(double(t[3]), 0.0, 1.0);
            if (t_coverage >= double(kInteriorCoverage)) {
                ++e.interior_pixels;
                if (!m_covered) ++e.interior_missed;
                for (int k = 0; k < 3; ++k) {
                    // an empty method pixel shows nothing: charged its whole radiance
                    const double d = (m_covered ? double(m[k]) : 0.0) - double(t[k]);
                    interior_sum += d * d;
                }
            }
            if (m_covered || t_coverage > 0.0) {
                ++e.covered_pixels;
                for (int k = 0; k < 3; ++k) {
                    const double d = (m_covered ? double(m[k]) : 0.0) - t_coverage * double(t[k]);
                    premultiplied_sum += d * d;
                }
            }
        }
    // no pixels: no error (reported with the counts, so it cannot pass unnoticed)
    if (e.interior_pixels > 0) e.mse = interior_sum / (3.0 * e.interior_pixels);
    if (e.covered_pixels > 0) e.mse_premultiplied = premultiplied_sum / (3.0 * e.covered_pixels);
    return e;
}

namespace {

// The options checked against the scene and the package; the pairs to render.
std::vector<ViewLightPair> validate(const Scene& scene, const Package& package,
                                    const FilteringOptions& options) {
    const PackageInfo& info = package.info;
    const int r = info.resolution;
    if (r != scene.btf.resolution)
        throw Error("filtering: the package's btf:resolution " + std::to_string(r) +
                    " is not the scene's btf.resolution " + std::to_string(scene.btf.resolution));
    if (std::abs(info.depth - scene.depth) > 1e-6f || info.tiled != scene.tiled)
        throw Error("filtering: the package's depth or tiling is not the scene's");
    if (package.mean.empty())
        throw Error("filtering: the package has no BTF parts (a surface-only package)");
    if (options.lods.empty()) throw Error("filtering: no lods to render");
    for (int lod : options.lods)
        if (lod < 0 || lod >= info.levels() || (r >> lod) < 1)
            throw Error("filtering: lod " + std::to_string(lod) + " outside [0, " +
                        std::to_string(info.levels() - 1) + "] (the package's pyramid levels)");
    if (options.truth_scale < 1 || r * options.truth_scale > 4096)
        throw Error("filtering: truth scale must be >= 1 with truth scale x R <= 4096");
    if (options.truth_spp < 1 || options.truth_spp > 1024)
        throw Error("filtering: truth spp must be in [1, 1024]");
    if (options.panel_size < 1 || options.panel_size > 1024)
        throw Error("filtering: panel size must be in [1, 1024]");
    std::vector<ViewLightPair> pairs = options.pairs.empty() ? filteringPairs() : options.pairs;
    for (const ViewLightPair& p : pairs)
        if (!p.inHemisphere())
            throw Error("filtering: pair " + p.text() + " outside the hemisphere");
    return pairs;
}

// (b), (c) or (d)'s settings for one image at `lod`.
RenderSettings methodSettings(FilterMethod method, const FilteringOptions& options,
                              const Direction& light, int lod) {
    RenderSettings s = options.gl;
    s.light = light.vector();
    s.shadows = true;  // and only if the scene has them (render_settings.h)
    s.show_lod = false;
    s.lod_bias = 0.0f;
    switch (method) {
        case FilterMethod::Btf:
            s.mode = RenderMode::Btf;
            s.interpolation = options.interpolation;
            // the rectified camera's own lod is log2(R / N) = lod; forced so that no rounding
            // of the footprint can move it
            s.lod = float(lod);
            break;
        case FilterMethod::ReliefMipmap:
            s.mode = RenderMode::Relief;
            s.texture_filter = TextureFilter::Mipmap;
            break;
        case FilterMethod::ReliefNone:
            s.mode = RenderMode::Relief;
            s.texture_filter = TextureFilter::None;
            break;
    }
    return s;
}

// The renderers of one comparison, set up once: GL for (b) to (d), the tracer of (a) at
// truth_scale x R pixels and truth_spp samples, and the synthesizer's own tracer (R, btf.spp)
// for the uncompressed pyramid of FilteringCell.
struct FilteringRenderers {
    FilteringRenderers(const Scene& scene, const Package& package, const FilteringOptions& options)
        : truth_size(scene.btf.resolution * options.truth_scale),
          gl(package),
          truth(truthScene(scene, truth_size, options.truth_spp)),
          synth(scene) {}

    static Scene truthScene(const Scene& scene, int size, int spp) {
        Scene truth = scene;
        truth.btf.resolution = size;
        truth.btf.spp = spp;
        return truth;
    }

    int truth_size;
    HeadlessRenderer gl;
    const Tracer truth;
    const Tracer synth;
};

// One pair's traced images and where its directions sit in the set.
struct PairImages {
    Direction view, light;
    Image truth_full, synth_full;  // (a) at truth_scale x R; the synthesizer's R-image
    int view_index = -1, light_index = -1;
};

// One lod of a pair: the truth and the three methods' images into `row`, their errors and
// where (b)'s error comes from.
FilteringCell renderCell(FilteringRenderers& renderers, const Package& package,
                         const FilteringOptions& options, const PairImages& pair, int lod,
                         std::array<Image, kFilterMethodCount + 1>& row) {
    const int r = package.info.resolution;
    FilteringCell cell;
    cell.lod = lod;
    cell.size = r >> lod;
    row[0] = boxFilterByCoverage(pair.truth_full, renderers.truth_size / cell.size);
    ViewSpec spec;
    spec.theta = pair.view.theta;
    spec.phi = pair.view.phi;
    spec.rectified = true;
    spec.width = spec.height = cell.size;
    const Camera camera = renderers.gl.camera(spec);
    for (int m = 0; m < kFilterMethodCount; ++m) {
        const RenderSettings s = methodSettings(kMethods[m], options, pair.light, lod);
        Timer timer;
        row[size_t(m) + 1] = renderers.gl.render(camera, s);
        cell.seconds[size_t(m)] = timer.seconds();
        cell.error[size_t(m)] = filterError(row[size_t(m) + 1], row[0]);
    }
    cell.pyramid_mse =
        filterError(opaque(boxFilterByCoverage(pair.synth_full, r / cell.size)), row[0]).mse;
    if (pair.view_index >= 0 && pair.light_index >= 0) {
        const Image level =
            levelImage(reconstructImage(package, pair.view_index, pair.light_index, lod), lod);
        cell.package_mse = filterError(opaque(level), row[0]).mse;
    }
    return cell;
}

// Every lod of pair number `index`; with an output folder, its PNG strip.
FilteringPairResult renderPair(FilteringRenderers& renderers, const Package& package,
                               const FilteringOptions& options, const ViewLightPair& pair,
                               size_t index) {
    FilteringPairResult pr;
    pr.pair = pair.wrapped();
    PairImages images;
    images.view = pr.pair.view();
    images.light = pr.pair.light();
    Timer timer;
    images.truth_full = renderers.truth.renderImage(images.view, images.light);
    pr.truth_seconds = timer.seconds();
    images.synth_full = renderers.synth.renderImage(images.view, images.light);
    images.view_index = setIndex(images.view);
    images.light_index = setIndex(images.light);

    std::vector<std::array<Image, kFilterMethodCount + 1>> strip(options.lods.size());
    for (size_t l = 0; l < options.lods.size(); ++l)
        pr.cells.push_back(
            renderCell(renderers, package, options, images, options.lods[l], strip[l]));
    if (!options.output_dir.empty()) {
        pr.image = pr.pair.imageName("filtering", index);
        writeImage(options.output_dir / pr.image, pairStrip(strip, options.panel_size));
    }
    return pr;
}

// Means over the pairs of lod number `l` of options.lods.
FilteringSummary summarizeLod(const std::vector<FilteringPairResult>& pairs, size_t l, int lod,
                              int resolution) {
    FilteringSummary s;
    s.lod = lod;
    s.size = resolution >> lod;
    const double n = double(pairs.size());
    for (const FilteringPairResult& pr : pairs) {
        const FilteringCell& c = pr.cells[l];
        for (int m = 0; m < kFilterMethodCount; ++m) {
            s.mean_mse[size_t(m)] += c.error[size_t(m)].mse / n;
            s.mean_mse_premultiplied[size_t(m)] += c.error[size_t(m)].mse_premultiplied / n;
        }
        s.mean_pyramid_mse += c.pyramid_mse / n;
        if (c.package_mse < 0) continue;
        ++s.pairs_in_set;
        s.mean_package_mse += c.package_mse;
        s.mean_btf_mse_in_set += c.error[size_t(FilterMethod::Btf)].mse;
    }
    if (s.pairs_in_set > 0) {
        s.mean_package_mse /= double(s.pairs_in_set);
        s.mean_btf_mse_in_set /= double(s.pairs_in_set);
    }
    const double mip = s.mean_mse[size_t(FilterMethod::ReliefMipmap)];
    // a perfect relief image leaves no room below it: ratio 0 only if the BTF is perfect too,
    // else huge (the target fails either way unless both are exact)
    const double btf = s.mean_mse[size_t(FilterMethod::Btf)];
    s.btf_to_mipmap = mip > 0 ? btf / mip : (btf > 0 ? 1e30 : 0.0);
    return s;
}

// Every lod >= kTargetMinLod meets the ratio, and there is one.
bool targetMet(const std::vector<FilteringSummary>& lods) {
    bool any_target_lod = false, all_met = true;
    for (const FilteringSummary& s : lods) {
        if (s.lod < kTargetMinLod) continue;
        any_target_lod = true;
        all_met = all_met && s.btf_to_mipmap <= kTargetBtfToMipmapRatio;
    }
    return any_target_lod && all_met;
}

json pairJson(const FilteringPairResult& pr) {
    json p = pr.pair.toJson();
    p["truth_seconds"] = pr.truth_seconds;
    p["image"] = pr.image.empty() ? json(nullptr) : json(pr.image);
    p["lods"] = json::array();
    for (const FilteringCell& c : pr.cells) {
        json cell = {{"lod", c.lod},
                     {"size", c.size},
                     {"pyramid_mse", c.pyramid_mse},
                     {"package_mse", c.package_mse < 0 ? json(nullptr) : json(c.package_mse)}};
        for (int m = 0; m < kFilterMethodCount; ++m) {
            json e = errorJson(c.error[size_t(m)]);
            e["seconds"] = c.seconds[size_t(m)];
            cell[filterMethodName(kMethods[m])] = e;
        }
        p["lods"].push_back(cell);
    }
    return p;
}

json summaryJson(const FilteringSummary& s) {
    json e = {{"lod", s.lod},
              {"size", s.size},
              {"btf_to_mipmap", s.btf_to_mipmap},
              {"pyramid_mean_mse", s.mean_pyramid_mse},
              {"pairs_in_set", s.pairs_in_set},
              {"package_mean_mse_in_set", s.mean_package_mse},
              {"btf_mean_mse_in_set", s.mean_btf_mse_in_set}};
    for (int m = 0; m < kFilterMethodCount; ++m)
        e[filterMethodName(kMethods[m])] = {
            {"mean_mse", s.mean_mse[size_t(m)]},
            {"mean_mse_premultiplied", s.mean_mse_premultiplied[size_t(m)]}};
    return e;
}

// The comparison's inputs: scene, package and settings.
json setupJson(const Scene& scene, const PackageInfo& info, const FilteringOptions& options) {
    json j;
    j["command"] = "bench-gl_filtering";
    j["scene"] = sceneJson(scene, options.scene_file, options.overrides);
    j["scene"]["bounces"] = scene.bounces;
    j["package"] = {{"file", options.package_file},
                    {"resolution", info.resolution},
                    {"levels", info.levels()},
                    {"components", {info.components[0], info.components[1], info.components[2]}},
                    {"spp", scene.btf.spp},
                    {"border", borderName(info.border, info.impute_passes)},
                    {"mean", toString(info.mean)}};
    j["settings"] = {{"lods", options.lods},
                     {"truth",
                      {{"size", info.resolution * options.truth_scale},
                       {"spp", options.truth_spp},
                       {"filter", "coverage-weighted box (the pyramid's), down to N"}}},
                     {"btf_interpolation", toString(options.interpolation)},
                     {"cone_steps", options.gl.cone_steps},
                     {"binary_steps", options.gl.binary_steps},
                     {"shadow_steps", options.gl.shadow_steps},
                     {"framing", "rectified (thesis eq. 3.9), N = R / 2^lod pixels across"}};
    return j;
}

// What filtering.json holds.
json filteringJson(const FilteringResult& result, const Scene& scene, const PackageInfo& info,
                   const FilteringOptions& options) {
    json j = setupJson(scene, info, options);
    j["metrics"] = {{"mse", "RGB MSE over pixels the truth covers completely (coverage >= " +
                                formatDegrees(kInteriorCoverage) +
                                "); a method's empty pixel counts as radiance 0"},
                    {"mse_premultiplied",
                     "RGB MSE of radiance x coverage over pixels either side covers (method "
                     "0/1, truth fraction)"},
                    {"mean", "over the pairs, per lod and method"}};
    j["methods"] = json::array();
    for (FilterMethod m : kMethods) j["methods"].push_back(filterMethodName(m));
    j["pairs"] = json::array();
    for (const FilteringPairResult& pr : result.pairs) j["pairs"].push_back(pairJson(pr));
    j["summary"] = json::array();
    for (const FilteringSummary& s : result.lods) j["summary"].push_back(summaryJson(s));
    j["target"] = {{"min_lod", kTargetMinLod},
                   {"btf_to_mipmap_at_most", kTargetBtfToMipmapRatio},
                   {"met", result.target_met}};
    return j;
}

}  // namespace

FilteringResult runFiltering(const Scene& scene, const Package& package,
                             const FilteringOptions& options) {
    const std::vector<ViewLightPair> pairs = validate(scene, package, options);
    Timer setup;
    FilteringRenderers renderers(scene, package, options);
    logVerbose("filtering: set up GL and Embree in " + std::to_string(setup.seconds()) + " s");
    const bool write = !options.output_dir.empty();
    if (write) createOutputFolder(options.output_dir);

    FilteringResult result;
    std::optional<Progress> progress;
    if (options.progress) progress.emplace("filtering", pairs.size());
    for (size_t i = 0; i < pairs.size(); ++i) {
        result.pairs.push_back(renderPair(renderers, package, options, pairs[i], i));
        if (progress) progress->advance();
    }
    if (progress) progress->finish();

    for (size_t l = 0; l < options.lods.size(); ++l)
        result.lods.push_back(
            summarizeLod(result.pairs, l, options.lods[l], package.info.resolution));
    result.target_met = targetMet(result.lods);
    result.json = filteringJson(result, scene, package.info, options);
    if (write) writeTextAtomic(options.output_dir / "filtering.json", result.json.dump(2) + "\n");
    return result;
}

}  // namespace btf
