// Thesis 5.5 / fig. 5.7 measured: how far the BTF renderer on a curved base (4.3.1) lands
// from the curved relief renderer (algorithm 5) it blends with, and from the Embree ground
// truth of the displaced surface (synth/curved_trace.h), for the BTF lookup variants of
// runtime/curved_renderer.h, with the same BTF on the flat tiled volume as the baseline.
//
//   bench-gl_curved SCENE.json PACKAGE.btf.exr -o DIR [--size N] [--ss K] [--views T,T,...]
//                   [--phi P] [--light T,P] [--interp MODE] [--set KEY=VALUE ...]
//
// PACKAGE is btf-synth's package of SCENE (with the same --set list): the BTF depends on the
// height field and the volume only, so the flat baseline renders the same package with its
// base switched to the plane. Per view theta (orbit camera around the object, azimuth P):
//  - the camera distance puts lod 0 (thesis eq. 4.2) at the object's centre for a tile of the
//    mean size (BaseSurface::heightScale): one BTF texel per pixel there;
//  - reference images, K x K samples per pixel: Embree (pixel-centred samples) and the GL
//    curved relief renderer (rendered K times larger, box-filtered), once with the scaling
//    factors at the ray's height and once as algorithm 5 has them (at the base);
//  - BTF images (lod from the distance, one sample per pixel) for the lookups "thesis"
//    (entry point, entry frame), "hit frame" (entry point, the hit's frame) and "hit" (the
//    hit's rectified projection and frame), and for each the flat reference (K x K): the
//    flat relief an exact BTF would hold for that lookup (CurvedOptions::flat_reference),
//    which splits the BTF's distance from the curved relief into the curvature's part
//    (flat reference vs curved relief) and the BTF's own (BTF vs flat reference);
//  - the flat baseline: the same view of a 16 x 16 tile patch at the distance of lod 0, relief
//    (K x K) against the BTF.
// MSE of RGB over the pixels every compared image covers fully. Writes DIR/curved.json, EXR
// images of the middle view (DIR/images/) and of a mixed-renderer transition (lod bias -1.5 ..
// 1.5) for the thesis's lookup and the hit lookup, and the base maps as PNG (fig. 4.4).
#include "bench/bench_util.h"
#include "core/base_surface.h"
#include "core/degrees.h"
#include "core/error.h"
#include "core/image.h"
#include "core/log.h"
#include "core/math.h"
#include "core/names.h"
#include "core/package.h"
#include "core/scene.h"
#include "runtime/base_maps.h"
#include "runtime/curved_renderer.h"
#include "runtime/gl_context.h"
#include "runtime/headless.h"
#include "synth/curved_trace.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

using namespace btf;
namespace fs = std::filesystem;

namespace {

struct Args {
    fs::path scene, package, out;
    int size = 192;
    int ss = 4;
    std::vector<float> views{20.0f, 45.0f, 65.0f, 80.0f};  // degrees
    float phi = 30.0f;
    std::string light = "45,150";
    std::string interp = "full";
    std::vector<std::string> overrides;
};

Args parseArgs(int argc, char** argv) {
    Args a;
    std::vector<std::string> positional;
    for (int i = 1; i < argc; ++i) {
        const std::string arg = argv[i];
        auto value = [&]() -> std::string {
            if (i + 1 >= argc) throw Error(arg + " needs a value");
            return argv[++i];
        };
        if (arg == "-o") {
            a.out = value();
        } else if (arg == "--size") {
            a.size = bench::parseCount(value(), arg, 16, 2048);
        } else if (arg == "--ss") {
            a.ss = bench::parseCount(value(), arg, 1, 8);
        } else if (arg == "--views") {
            a.views.clear();
            for (const std::string& item : bench::split(value(), ','))
                a.views.push_back(bench::parseFloat(item, arg));
            if (a.views.empty()) throw Error("--views: no view");
        } else if (arg == "--phi") {
            a.phi = bench::parseFloat(value(), arg);
        } else if (arg == "--light") {
            a.light = value();
        } else if (arg == "--interp") {
            a.interp = value();
        } else if (arg == "--set") {
            a.overrides.push_back(value());
        } else if (!arg.empty() && arg[0] == '-') {
            throw Error("unknown option " + arg);
        } else {
            positional.push_back(arg);
        }
    }
    if (positional.size() != 2 || a.out.empty())
        throw Error(
            "usage: bench-gl_curved SCENE.json PACKAGE.btf.exr -o DIR [--size N] [--ss K] "
            "[--views T,T,...] [--phi P] [--light T,P] [--interp MODE] [--set KEY=VALUE ...]");
    a.scene = positional[0];
    a.package = positional[1];
    return a;
}

// Box filter of k x k pixel blocks: the mean of the samples (RGB 0 where a sample missed),
// A = the covered fraction.
Image boxDown(const Image& big, int k) {
    Image out(big.width / k, big.height / k, 4);
    for (int y = 0; y < out.height; ++y)
        for (int x = 0; x < out.width; ++x)
            for (int c = 0; c < 4; ++c) {
                float sum = 0.0f;
                for (int b = 0; b < k; ++b)
                    for (int a = 0; a < k; ++a) sum += big.at(x * k + a, y * k + b, c);
                out.at(x, y, c) = sum / float(k * k);
            }
    return out;
}

constexpr int kBlurBlock = 4;  // pixels per side of the blocks mse_blur compares

// Agreement of image a with reference b over the pixels every mask covers fully (A >= 0.999:
// no silhouette pixel, where coverage rather than shading would be compared):
//  - mse: RGB per pixel;
//  - mse_blur: RGB of 4 x 4 pixel blocks (block means, blocks covered fully), the
//    illumination-level difference fig. 5.7 shows, without the pixel-level detail that a
//    shift of a fraction of a pixel or the BTF's own noise dominates;
//  - bias: (mean of a - mean of b) / mean of b, over the RGB values.
nlohmann::json compare(const Image& a, const Image& b, const std::vector<const Image*>& masks) {
    auto inside = [&](int x, int y) {
        for (const Image* mask : masks)
            if (mask->at(x, y, 3) < 0.999f) return false;
        return true;
    };
    double sum = 0.0, mean_a = 0.0, mean_b = 0.0;
    long pixels = 0;
    for (int y = 0; y < a.height; ++y)
        for (int x = 0; x < a.width; ++x) {
            if (!inside(x, y)) continue;
            for (int c = 0; c < 3; ++c) {
                const double d = double(a.at(x, y, c)) - double(b.at(x, y, c));
                sum += d * d;
                mean_a += a.at(x, y, c);
                mean_b += b.at(x, y, c);
            }
            ++pixels;
        }
    const int block = kBlurBlock;
    double blur_sum = 0.0;
    long blocks = 0;
    for (int by = 0; by + block <= a.height; by += block)
        for (int bx = 0; bx + block <= a.width; bx += block) {
            bool full = true;
            double d[3] = {0.0, 0.0, 0.0};
            for (int y = by; y < by + block; ++y)
                for (int x = bx; x < bx + block; ++x) {
                    full = full && inside(x, y);
                    for (int c = 0; c < 3; ++c)
                        d[c] += double(a.at(x, y, c)) - double(b.at(x, y, c));
                }
            if (!full) continue;
            for (double e : d) blur_sum += (e / (block * block)) * (e / (block * block));
            ++blocks;
        }
    nlohmann::json m;
    m["pixels"] = pixels;
    m["mse"] = pixels > 0 ? sum / (3.0 * double(pixels)) : 0.0;
    m["mse_blur"] = blocks > 0 ? blur_sum / (3.0 * double(blocks)) : 0.0;
    m["bias"] = mean_b > 0.0 ? (mean_a - mean_b) / mean_b : 0.0;
    return m;
}

double meanRadiance(const Image& a, const std::vector<const Image*>& masks) {
    double sum = 0.0;
    long n = 0;
    for (int y = 0; y < a.height; ++y)
        for (int x = 0; x < a.width; ++x) {
            bool inside = true;
            for (const Image* mask : masks) inside = inside && mask->at(x, y, 3) >= 0.999f;
            if (!inside) continue;
            sum += (a.at(x, y, 0) + a.at(x, y, 1) + a.at(x, y, 2)) / 3.0;
            ++n;
        }
    return n > 0 ? sum / double(n) : 0.0;
}

// The fraction of pixels whose coverage differs by more than half a pixel.
double coverageDisagreement(const Image& a, const Image& b) {
    long n = 0;
    for (int y = 0; y < a.height; ++y)
        for (int x = 0; x < a.width; ++x) n += std::abs(a.at(x, y, 3) - b.at(x, y, 3)) > 0.5f;
    return double(n) / double(a.width * a.height);
}

void writeExr(const fs::path& path, const Image& image) {
    writeImage(path, image);  // atomic by itself
}

// Thesis fig. 4.4: the normal and tangent maps (RGB = 0.5 + 0.5 xyz) and the scaling factors
// (R = s_u, G = s_v, over their largest value), u to the right, v up.
void writeMaps(const fs::path& dir, const BaseMaps& maps) {
    const std::vector<float> normal = maps.read(0), tangent = maps.read(1);
    Image n(maps.width(), maps.height(), 3), t = n, s = n;
    float largest = 0.0f;
    for (size_t k = 0; k < normal.size(); k += 4)
        largest = std::max({largest, normal[k + 3], tangent[k + 3]});
    for (int j = 0; j < maps.height(); ++j)
        for (int i = 0; i < maps.width(); ++i) {
            const size_t k = (size_t(j) * size_t(maps.width()) + size_t(i)) * 4;
            const int row = maps.height() - 1 - j;  // GL row 0 is v = 0: the bottom
            for (int c = 0; c < 3; ++c) {
                n.at(i, row, c) = 0.5f + 0.5f * normal[k + size_t(c)];
                t.at(i, row, c) = 0.5f + 0.5f * tangent[k + size_t(c)];
            }
            // largest > 0: the torus's and sphere's factors are positive off the poles
            s.at(i, row, 0) = normal[k + 3] / std::max(largest, 1e-20f);
            s.at(i, row, 1) = tangent[k + 3] / std::max(largest, 1e-20f);
        }
    writeImage(dir / "normal_map.png", n);
    writeImage(dir / "tangent_map.png", t);
    writeImage(dir / "scale_map.png", s);
}

Package withPlaneBase(Package package) {
    package.info.base_shape = BaseShape::Plane;
    package.info.base_params = "{}";
    nlohmann::json scene = nlohmann::json::parse(package.info.scene_json);
    scene["base"] = {{"shape", toString(BaseShape::Plane)}, {"params", nlohmann::json::object()}};
    package.info.scene_json = scene.dump();  // for people, like the header's btf:scene
    return package;
}

struct Lookup {
    const char* name;
    BtfFrame frame;
    BtfPoint point;
};
const Lookup kLookups[3] = {{"thesis", BtfFrame::Entry, BtfPoint::Entry},
                            {"hit_frame", BtfFrame::Hit, BtfPoint::Entry},
                            {"hit", BtfFrame::Hit, BtfPoint::Hit}};

// --light THETA,PHI in degrees as a world-space direction: any theta (a light below the
// object's equator is fine).
glm::vec3 parseLight(const std::string& text) {
    const std::optional<std::pair<float, float>> degrees = parseDegreePair(text);
    if (!degrees || !std::isfinite(degrees->first) || !std::isfinite(degrees->second))
        throw Error("--light: expected THETA,PHI in degrees, got '" + text + "'");
    return sphericalDirection(radians(degrees->first), radians(degrees->second));
}

// The package, checked against what the bench needs: a curved base and the BTF parts.
Package readCurvedPackage(const fs::path& path) {
    Package package = readPackage(path);
    if (!packageBase(package.info))
        throw Error(path.string() + ": the package's scene has no curved base");
    if (package.info.resolution <= 0 || package.mean.empty())
        throw Error(path.string() + ": the package has no BTF parts");
    return package;
}

// What every step shares: the inputs, the two renderers and the settings they render with.
struct Bench {
    const Args& a;
    const Package& package;
    const BaseSurface& base;
    const CurvedTracer& tracer;
    HeadlessRenderer& curved;
    HeadlessRenderer& flat;
    CurvedRenderer& renderer;
    CurvedOptions defaults;
    glm::vec3 light;
    float distance = 0.0f, flat_distance = 0.0f;
    static constexpr int kFlatRepeat = 16;
    RenderSettings relief, btf;

    // The orbit camera at view theta `theta_deg`, azimuth --phi, at the distance of lod 0.
    ViewSpec orbit(float theta_deg) const {
        ViewSpec view;
        view.theta = radians(theta_deg);
        view.phi = radians(a.phi);
        view.distance = distance;
        view.width = view.height = a.size;
        return view;
    }
    void useLookup(const Lookup& lookup) {
        renderer.options().btf_frame = lookup.frame;
        renderer.options().btf_point = lookup.point;
    }
};

// lod 0 at distance d: d R footprint / tile = 1, footprint = 2 tan(fovy / 2) / size; the
// flat patch's tile is 1.
void placeCameras(Bench& b) {
    const float fovy = OrbitView{}.fovy;
    const float r = float(b.package.info.resolution);
    const float footprint = 2.0f * std::tan(0.5f * fovy) / float(b.a.size);
    b.distance = b.base.heightScale() / (r * footprint);
    b.flat_distance = 1.0f / (r * footprint);
}

void makeSettings(Bench& b) {
    b.relief.mode = RenderMode::Relief;
    b.relief.light = b.light;
    b.btf = b.relief;
    b.btf.mode = RenderMode::Btf;
    b.btf.interpolation = parseInterpolation(b.a.interp);
}

// The images of one view: the references, the BTF per lookup with its flat reference, and
// the flat baseline.
struct ViewImages {
    Image gt, relief_ss, relief_alg5;
    std::vector<Image> btfs, references;  // per kLookups
    Image flat_ref, flat_image;
};

// The curved relief (scaling at the ray's height and as algorithm 5 has it) and the BTF per
// lookup with its flat reference, K x K samples per pixel where a reference.
void renderCurved(Bench& b, const ViewSpec& view, ViewImages& images) {
    ViewSpec big = view;
    big.width = big.height = b.a.size * b.a.ss;
    const Camera camera = makeCamera(b.package.info, view);
    const Camera big_camera = makeCamera(b.package.info, big);
    b.renderer.options() = b.defaults;
    b.renderer.options().scale_at_height = true;
    images.relief_ss = boxDown(b.curved.render(big_camera, b.relief), b.a.ss);
    b.renderer.options().scale_at_height = false;
    images.relief_alg5 = boxDown(b.curved.render(big_camera, b.relief), b.a.ss);
    b.renderer.options() = b.defaults;
    for (const Lookup& lookup : kLookups) {
        b.useLookup(lookup);
        images.btfs.push_back(b.curved.render(camera, b.btf));
        b.renderer.options().flat_reference = true;
        images.references.push_back(boxDown(b.curved.render(big_camera, b.btf), b.a.ss));
        b.renderer.options().flat_reference = false;
    }
    b.renderer.options() = b.defaults;
}

// The flat baseline: the same view of a 16 x 16 tile patch at the distance of lod 0.
void renderFlat(Bench& b, const ViewSpec& view, ViewImages& images) {
    ViewSpec flat_view = view;
    flat_view.distance = b.flat_distance;
    ViewSpec flat_big = flat_view;
    flat_big.width = flat_big.height = b.a.size * b.a.ss;
    RenderSettings flat_relief = b.relief, flat_btf = b.btf;
    flat_relief.repeat = flat_btf.repeat = Bench::kFlatRepeat;
    const PackageInfo& info = b.flat.textures().info();
    images.flat_ref =
        boxDown(b.flat.render(makeCamera(info, flat_big, Bench::kFlatRepeat), flat_relief), b.a.ss);
    images.flat_image = b.flat.render(makeCamera(info, flat_view, Bench::kFlatRepeat), flat_btf);
}

ViewImages renderView(Bench& b, float theta, double& gt_seconds, double& gl_seconds) {
    const ViewSpec view = b.orbit(theta);
    const Camera camera = makeCamera(b.package.info, view);
    ViewImages images;
    Timer gt_timer;
    CurvedTraceOptions trace;
    trace.samples_per_axis = b.a.ss;
    images.gt =
        b.tracer.render({camera.eye, camera.inv_view_proj, b.a.size, b.a.size}, b.light, trace);
    gt_seconds += gt_timer.seconds();
    Timer gl_timer;
    renderCurved(b, view, images);
    renderFlat(b, view, images);
    gl_seconds += gl_timer.seconds();
    return images;
}

nlohmann::json compareView(float theta, const ViewImages& im) {
    const std::vector<const Image*> masks = {&im.gt, &im.relief_ss, &im.relief_alg5, &im.btfs[0]};
    nlohmann::json v;
    v["theta"] = theta;
    v["mean_radiance"] = meanRadiance(im.gt, masks);
    v["relief_vs_embree"] = compare(im.relief_ss, im.gt, masks);
    v["relief_alg5_vs_embree"] = compare(im.relief_alg5, im.gt, masks);
    v["coverage_disagreement"] = coverageDisagreement(im.relief_ss, im.gt);
    v["coverage_disagreement_alg5"] = coverageDisagreement(im.relief_alg5, im.gt);
    for (size_t k = 0; k < im.btfs.size(); ++k)
        v["btf"][kLookups[k].name] = {
            {"vs_relief", compare(im.btfs[k], im.relief_ss, masks)},
            {"vs_embree", compare(im.btfs[k], im.gt, masks)},
            {"vs_flat_reference", compare(im.btfs[k], im.references[k], masks)},
            {"flat_reference_vs_relief", compare(im.references[k], im.relief_ss, masks)}};
    const std::vector<const Image*> flat_masks = {&im.flat_ref, &im.flat_image};
    v["flat_btf_vs_relief"] = compare(im.flat_image, im.flat_ref, flat_masks);
    v["flat_mean_radiance"] = meanRadiance(im.flat_ref, flat_masks);
    return v;
}

void writeViewImages(const fs::path& dir, const ViewImages& im) {
    writeExr(dir / "embree.exr", im.gt);
    writeExr(dir / "relief.exr", im.relief_ss);
    writeExr(dir / "relief_alg5.exr", im.relief_alg5);
    for (size_t k = 0; k < im.btfs.size(); ++k) {
        writeExr(dir / (std::string("btf_") + kLookups[k].name + ".exr"), im.btfs[k]);
        writeExr(dir / (std::string("flat_reference_") + kLookups[k].name + ".exr"),
                 im.references[k]);
    }
    writeExr(dir / "flat_relief.exr", im.flat_ref);
    writeExr(dir / "flat_btf.exr", im.flat_image);
}

// The mixed renderer's transition (fig. 5.7) at `theta`: lod biased as if the object moved
// away, for the thesis's lookup and the hit lookup. Returns the biases.
nlohmann::json renderStrip(Bench& b, float theta) {
    nlohmann::json strip = nlohmann::json::array();
    const Camera camera = makeCamera(b.package.info, b.orbit(theta));
    RenderSettings mixed = b.btf;
    mixed.mode = RenderMode::Mixed;
    for (float bias : {-1.5f, -0.5f, 0.5f, 1.5f}) {
        mixed.lod_bias = bias;
        char name[64];
        for (const Lookup& lookup : {kLookups[0], kLookups[2]}) {
            b.useLookup(lookup);
            std::snprintf(name, sizeof(name), "mixed_%s_%+.1f.exr", lookup.name, double(bias));
            writeExr(b.a.out / "images" / name, b.curved.render(camera, mixed));
        }
        strip.push_back(bias);
    }
    b.renderer.options() = b.defaults;
    return strip;
}

// Frame times of the lookups and the relief at `theta` (llvmpipe: compare them with each
// other only).
nlohmann::json timeLookups(Bench& b, float theta) {
    nlohmann::json timing;
    const Camera camera = makeCamera(b.package.info, b.orbit(theta));
    for (const Lookup& lookup : kLookups) {
        b.useLookup(lookup);
        timing[lookup.name] = b.curved.time(camera, b.btf, 3).median_ms;
    }
    b.renderer.options() = b.defaults;
    timing["relief"] = b.curved.time(camera, b.relief, 3).median_ms;
    return timing;
}

// The run's settings and geometry, as curved.json has them beside the measurements.
nlohmann::json settingsJson(const Bench& b) {
    const Args& a = b.a;
    nlohmann::json out;
    out["scene"] = a.scene.string();
    out["package"] = a.package.string();
    out["overrides"] = a.overrides;
    out["size"] = a.size;
    out["ss"] = a.ss;
    out["phi"] = a.phi;
    out["light"] = a.light;
    out["interp"] = a.interp;
    out["resolution"] = b.package.info.resolution;
    out["height_scale"] = b.base.heightScale();
    out["repeat"] = {b.base.repeat().x, b.base.repeat().y};
    out["blur_block"] = kBlurBlock;
    out["shell_margin"] = b.renderer.shellMargin();
    out["step_texels"] = b.defaults.step_texels;
    out["height_steps"] = b.defaults.height_steps;
    out["binary_steps"] = b.relief.binary_steps;
    out["volume_thickness"] = b.base.heightScale() * b.package.info.depth;
    out["distance"] = b.distance;
    out["flat_distance"] = b.flat_distance;
    out["flat_repeat"] = Bench::kFlatRepeat;
    return out;
}

int run(int argc, char** argv) {
    const Args a = parseArgs(argc, argv);
    Timer total;
    const Scene scene = loadScene(a.scene, a.overrides);
    const BaseSurface base = BaseSurface::fromScene(scene);
    if (!base.curved()) throw Error(a.scene.string() + ": the scene's base is not curved");
    const Package package = readCurvedPackage(a.package);
    const glm::vec3 light = parseLight(a.light);
    fs::create_directories(a.out / "images");

    Timer setup;
    const CurvedTracer tracer(scene);
    HeadlessRenderer curved(package);
    HeadlessRenderer flat(withPlaneBase(package));
    const double setup_seconds = setup.seconds();
    CurvedRenderer& renderer = *curved.curved();
    // Distances and render settings follow from placeCameras and makeSettings below.
    Bench b{a,     package, base, tracer, curved, flat, renderer, renderer.options(),
            light, 0.0f,    0.0f, {},     {}};
    curved.context().makeCurrent();  // the flat renderer's context was made current last
    writeMaps(a.out / "images", renderer.maps());
    placeCameras(b);
    makeSettings(b);

    nlohmann::json views = nlohmann::json::array();
    const size_t image_view = a.views.size() / 2;
    double gt_seconds = 0.0, gl_seconds = 0.0;
    for (size_t n = 0; n < a.views.size(); ++n) {
        const ViewImages images = renderView(b, a.views[n], gt_seconds, gl_seconds);
        views.push_back(compareView(a.views[n], images));
        logInfo("bench-gl_curved: view " + std::to_string(int(a.views[n])) + " done");
        if (n == image_view) writeViewImages(a.out / "images", images);
    }
    const nlohmann::json strip = renderStrip(b, a.views[image_view]);
    const nlohmann::json timing = timeLookups(b, a.views[image_view]);

    nlohmann::json out = settingsJson(b);
    out["image_view"] = a.views[image_view];
    out["strip_bias"] = strip;
    out["views"] = views;
    out["frame_ms"] = timing;
    out["seconds"] = {{"setup", setup_seconds},
                      {"embree", gt_seconds},
                      {"gl", gl_seconds},
                      {"total", total.seconds()}};
    bench::writeJson(out, (a.out / "curved.json").string(), 2);
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    return bench::guardedMain("bench-gl_curved", run, argc, argv);
}
