#include "check/filtering.h"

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

void requireRgba(const Image& image, const char* what) {
    if (image.channels != 4 || image.width < 1 || image.height < 1)
        throw Error(std::string("filtering: the ") + what + " image is not a non-empty RGBA image");
}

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
    requireRgba(image, "input");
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
    requireRgba(method, "method");
    requireRgba(truth, "truth");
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

FilteringResult runFiltering(const Scene& scene_in, const Package& package,
                             const FilteringOptions& options) {
    const PackageInfo& info = package.info;
    const int r = info.resolution;
    if (r != scene_in.btf.resolution)
        throw Error("filtering: the package's btf:resolution " + std::to_string(r) +
                    " is not the scene's btf.resolution " +
                    std::to_string(scene_in.btf.resolution));
    if (std::abs(info.depth - scene_in.depth) > 1e-6f || info.tiled != scene_in.tiled)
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
    const std::vector<ViewLightPair> pairs =
        options.pairs.empty() ? filteringPairs() : options.pairs;
    for (const ViewLightPair& p : pairs)
        if (!p.inHemisphere())
            throw Error("filtering: pair " + p.text() + " outside the hemisphere");

    // (a): the same scene at truth_scale x R pixels, truth_spp stratified samples each.
    Scene truth_scene = scene_in;
    const int truth_size = r * options.truth_scale;
    truth_scene.btf.resolution = truth_size;
    truth_scene.btf.spp = options.truth_spp;
    Timer setup;
    HeadlessRenderer gl(package);
    const Tracer tracer(truth_scene);
    // The synthesizer's own images (R, btf.spp): the uncompressed pyramid of FilteringCell.
    const Tracer synth_tracer(scene_in);
    logVerbose("filtering: set up GL and Embree in " + std::to_string(setup.seconds()) + " s");

    const bool write = !options.output_dir.empty();
    if (write) createOutputFolder(options.output_dir);

    FilteringResult result;
    std::optional<Progress> progress;
    if (options.progress) progress.emplace("filtering", pairs.size());
    for (size_t i = 0; i < pairs.size(); ++i) {
        FilteringPairResult pr;
        pr.pair = pairs[i];
        pr.pair.view_phi = wrapDegrees360(pr.pair.view_phi);
        pr.pair.light_phi = wrapDegrees360(pr.pair.light_phi);
        const Direction view{radians(pr.pair.view_theta), radians(pr.pair.view_phi)};
        const Direction light{radians(pr.pair.light_theta), radians(pr.pair.light_phi)};

        Timer timer;
        const Image truth_full = tracer.renderImage(view, light);
        pr.truth_seconds = timer.seconds();
        const Image synth_full = synth_tracer.renderImage(view, light);
        const int view_index = setIndex(view), light_index = setIndex(light);

        std::vector<std::array<Image, kFilterMethodCount + 1>> strip;
        for (int lod : options.lods) {
            FilteringCell cell;
            cell.lod = lod;
            cell.size = r >> lod;
            std::array<Image, kFilterMethodCount + 1> row;
            row[0] = boxFilterByCoverage(truth_full, truth_size / cell.size);

            ViewSpec spec;
            spec.theta = view.theta;
            spec.phi = view.phi;
            spec.rectified = true;
            spec.width = spec.height = cell.size;
            const Camera camera = makeCamera(info, spec);
            for (int m = 0; m < kFilterMethodCount; ++m) {
                RenderSettings s = options.gl;
                s.light = light.vector();
                s.shadows = true;  // and only if the scene has them (render_settings.h)
                s.show_lod = false;
                s.lod_bias = 0.0f;
                switch (kMethods[m]) {
                    case FilterMethod::Btf:
                        s.mode = RenderMode::Btf;
                        s.interpolation = options.interpolation;
                        // the rectified camera's own lod is log2(R / N) = lod; forced so
                        // that no rounding of the footprint can move it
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
                timer.reset();
                row[size_t(m) + 1] = gl.render(camera, s);
                cell.seconds[size_t(m)] = timer.seconds();
                cell.error[size_t(m)] = filterError(row[size_t(m) + 1], row[0]);
            }
            cell.pyramid_mse =
                filterError(opaque(boxFilterByCoverage(synth_full, r / cell.size)), row[0]).mse;
            if (view_index >= 0 && light_index >= 0) {
                const Image level =
                    levelImage(reconstructImage(package, view_index, light_index, lod), lod);
                cell.package_mse = filterError(opaque(level), row[0]).mse;
            }
            pr.cells.push_back(cell);
            strip.push_back(std::move(row));
        }
        if (write) {
            char name[160];
            std::snprintf(name, sizeof(name), "filtering_%02zu_v%s_%s_l%s_%s.png", i,
                          formatDegrees(pr.pair.view_theta).c_str(),
                          formatDegrees(pr.pair.view_phi).c_str(),
                          formatDegrees(pr.pair.light_theta).c_str(),
                          formatDegrees(pr.pair.light_phi).c_str());
            pr.image = name;
            writeImage(options.output_dir / pr.image, pairStrip(strip, options.panel_size));
        }
        result.pairs.push_back(std::move(pr));
        if (progress) progress->advance();
    }
    if (progress) progress->finish();

    // Means over the pairs, per lod.
    bool any_target_lod = false, all_met = true;
    for (size_t l = 0; l < options.lods.size(); ++l) {
        FilteringSummary s;
        s.lod = options.lods[l];
        s.size = r >> s.lod;
        for (const FilteringPairResult& pr : result.pairs)
            for (int m = 0; m < kFilterMethodCount; ++m) {
                s.mean_mse[size_t(m)] += pr.cells[l].error[size_t(m)].mse / double(pairs.size());
                s.mean_mse_premultiplied[size_t(m)] +=
                    pr.cells[l].error[size_t(m)].mse_premultiplied / double(pairs.size());
            }
        for (const FilteringPairResult& pr : result.pairs) {
            const FilteringCell& c = pr.cells[l];
            s.mean_pyramid_mse += c.pyramid_mse / double(pairs.size());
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
        // a perfect relief image leaves no room below it: ratio 0 only if the BTF is perfect
        // too, else huge (the target fails either way unless both are exact)
        const double btf = s.mean_mse[size_t(FilterMethod::Btf)];
        s.btf_to_mipmap = mip > 0 ? btf / mip : (btf > 0 ? 1e30 : 0.0);
        if (s.lod >= kTargetMinLod) {
            any_target_lod = true;
            all_met = all_met && s.btf_to_mipmap <= kTargetBtfToMipmapRatio;
        }
        result.lods.push_back(s);
    }
    result.target_met = any_target_lod && all_met;

    json& j = result.json;
    j["command"] = "bench-gl_filtering";
    j["scene"] = sceneJson(scene_in, options.scene_file, options.overrides);
    j["scene"]["bounces"] = scene_in.bounces;
    j["package"] = {{"file", options.package_file},
                    {"resolution", r},
                    {"levels", info.levels()},
                    {"components", {info.components[0], info.components[1], info.components[2]}},
                    {"spp", scene_in.btf.spp},
                    {"border", borderName(info.border, info.impute_passes)},
                    {"mean", toString(info.mean)}};
    j["settings"] = {{"lods", options.lods},
                     {"truth",
                      {{"size", truth_size},
                       {"spp", options.truth_spp},
                       {"filter", "coverage-weighted box (the pyramid's), down to N"}}},
                     {"btf_interpolation", interpolationName(options.interpolation)},
                     {"cone_steps", options.gl.cone_steps},
                     {"binary_steps", options.gl.binary_steps},
                     {"shadow_steps", options.gl.shadow_steps},
                     {"framing", "rectified (thesis eq. 3.9), N = R / 2^lod pixels across"}};
    j["metrics"] = {{"mse", "RGB MSE over pixels the truth covers completely (coverage >= " +
                                formatDegrees(kInteriorCoverage) +
                                "); a method's empty pixel counts as radiance 0"},
                    {"mse_premultiplied",
                     "RGB MSE of radiance x coverage over pixels either "
                     "side covers (method 0/1, truth "
                     "fraction)"},
                    {"mean", "over the pairs, per lod and method"}};
    j["methods"] = json::array();
    for (FilterMethod m : kMethods) j["methods"].push_back(filterMethodName(m));
    j["pairs"] = json::array();
    for (const FilteringPairResult& pr : result.pairs) {
        json p = {{"view", {{"theta", pr.pair.view_theta}, {"phi", pr.pair.view_phi}}},
                  {"light", {{"theta", pr.pair.light_theta}, {"phi", pr.pair.light_phi}}},
                  {"truth_seconds", pr.truth_seconds},
                  {"image", pr.image.empty() ? json(nullptr) : json(pr.image)},
                  {"lods", json::array()}};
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
        j["pairs"].push_back(p);
    }
    j["summary"] = json::array();
    for (const FilteringSummary& s : result.lods) {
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
        j["summary"].push_back(e);
    }
    j["target"] = {{"min_lod", kTargetMinLod},
                   {"btf_to_mipmap_at_most", kTargetBtfToMipmapRatio},
                   {"met", result.target_met}};
    if (write) writeTextAtomic(options.output_dir / "filtering.json", j.dump(2) + "\n");
    return result;
}

}  // namespace btf
