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
    scene["base"] = {{"shape", "plane"}, {"params", nlohmann::json::object()}};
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

int run(int argc, char** argv) {
    const Args a = parseArgs(argc, argv);
    Timer total;
    const Scene scene = loadScene(a.scene, a.overrides);
    const BaseSurface base = BaseSurface::fromScene(scene);
    if (!base.curved()) throw Error(a.scene.string() + ": the scene's base is not curved");
    const Package package = readPackage(a.package);
    if (!packageBase(package.info))
        throw Error(a.package.string() + ": the package's scene has no curved base");
    if (package.info.resolution <= 0 || package.mean.empty())
        throw Error(a.package.string() + ": the package has no BTF parts");
    const std::optional<std::pair<float, float>> light_degrees = parseDegreePair(a.light);
    if (!light_degrees || !std::isfinite(light_degrees->first) ||
        !std::isfinite(light_degrees->second))
        throw Error("--light: expected THETA,PHI in degrees, got '" + a.light + "'");
    // world space: any theta (a light below the object's equator is fine)
    const glm::vec3 light =
        sphericalDirection(radians(light_degrees->first), radians(light_degrees->second));
    fs::create_directories(a.out / "images");

    Timer setup;
    const CurvedTracer tracer(scene);
    HeadlessRenderer curved(package);
    HeadlessRenderer flat(withPlaneBase(package));
    const double setup_seconds = setup.seconds();
    CurvedRenderer& renderer = *curved.curved();
    const CurvedOptions defaults = renderer.options();
    curved.context().makeCurrent();  // the flat renderer's context was made current last
    writeMaps(a.out / "images", renderer.maps());

    // lod 0 at distance d: d R footprint / tile = 1, footprint = 2 tan(fovy / 2) / size.
    const float fovy = OrbitView{}.fovy;
    const float r = float(package.info.resolution);
    const float footprint = 2.0f * std::tan(0.5f * fovy) / float(a.size);
    const float distance = base.heightScale() / (r * footprint);
    const float flat_distance = 1.0f / (r * footprint);
    const int flat_repeat = 16;

    RenderSettings relief;
    relief.mode = RenderMode::Relief;
    relief.light = light;
    RenderSettings btf = relief;
    btf.mode = RenderMode::Btf;
    btf.interpolation = parseInterpolation(a.interp);

    // The orbit camera at view theta `theta_deg`, azimuth --phi, at the distance of lod 0.
    auto orbit = [&](float theta_deg) {
        ViewSpec view;
        view.theta = radians(theta_deg);
        view.phi = radians(a.phi);
        view.distance = distance;
        view.width = view.height = a.size;
        return view;
    };

    nlohmann::json views = nlohmann::json::array();
    const size_t image_view = a.views.size() / 2;
    double gt_seconds = 0.0, gl_seconds = 0.0;
    for (size_t n = 0; n < a.views.size(); ++n) {
        const ViewSpec view = orbit(a.views[n]);
        ViewSpec big = view;
        big.width = big.height = a.size * a.ss;
        const Camera camera = makeCamera(package.info, view);
        const Camera big_camera = makeCamera(package.info, big);

        Timer gt_timer;
        CurvedTraceOptions trace;
        trace.samples_per_axis = a.ss;
        const Image gt =
            tracer.render({camera.eye, camera.inv_view_proj, a.size, a.size}, light, trace);
        gt_seconds += gt_timer.seconds();

        Timer gl_timer;
        renderer.options() = defaults;
        renderer.options().scale_at_height = true;
        const Image relief_ss = boxDown(curved.render(big_camera, relief), a.ss);
        renderer.options().scale_at_height = false;
        const Image relief_alg5 = boxDown(curved.render(big_camera, relief), a.ss);
        renderer.options() = defaults;
        std::vector<Image> btfs, references;
        for (const Lookup& lookup : kLookups) {
            renderer.options().btf_frame = lookup.frame;
            renderer.options().btf_point = lookup.point;
            btfs.push_back(curved.render(camera, btf));
            renderer.options().flat_reference = true;
            references.push_back(boxDown(curved.render(big_camera, btf), a.ss));
            renderer.options().flat_reference = false;
        }
        renderer.options() = defaults;

        ViewSpec flat_view = view;
        flat_view.distance = flat_distance;
        ViewSpec flat_big = flat_view;
        flat_big.width = flat_big.height = a.size * a.ss;
        RenderSettings flat_relief = relief, flat_btf = btf;
        flat_relief.repeat = flat_btf.repeat = flat_repeat;
        const Image flat_ref = boxDown(
            flat.render(makeCamera(flat.textures().info(), flat_big, flat_repeat), flat_relief),
            a.ss);
        const Image flat_image =
            flat.render(makeCamera(flat.textures().info(), flat_view, flat_repeat), flat_btf);
        gl_seconds += gl_timer.seconds();

        const std::vector<const Image*> masks = {&gt, &relief_ss, &relief_alg5, &btfs[0]};
        nlohmann::json v;
        v["theta"] = a.views[n];
        v["mean_radiance"] = meanRadiance(gt, masks);
        v["relief_vs_embree"] = compare(relief_ss, gt, masks);
        v["relief_alg5_vs_embree"] = compare(relief_alg5, gt, masks);
        v["coverage_disagreement"] = coverageDisagreement(relief_ss, gt);
        v["coverage_disagreement_alg5"] = coverageDisagreement(relief_alg5, gt);
        for (size_t k = 0; k < btfs.size(); ++k)
            v["btf"][kLookups[k].name] = {
                {"vs_relief", compare(btfs[k], relief_ss, masks)},
                {"vs_embree", compare(btfs[k], gt, masks)},
                {"vs_flat_reference", compare(btfs[k], references[k], masks)},
                {"flat_reference_vs_relief", compare(references[k], relief_ss, masks)}};
        const std::vector<const Image*> flat_masks = {&flat_ref, &flat_image};
        v["flat_btf_vs_relief"] = compare(flat_image, flat_ref, flat_masks);
        v["flat_mean_radiance"] = meanRadiance(flat_ref, flat_masks);
        views.push_back(v);
        logInfo("bench-gl_curved: view " + std::to_string(int(a.views[n])) + " done");

        if (n == image_view) {
            const fs::path dir = a.out / "images";
            writeExr(dir / "embree.exr", gt);
            writeExr(dir / "relief.exr", relief_ss);
            writeExr(dir / "relief_alg5.exr", relief_alg5);
            for (size_t k = 0; k < btfs.size(); ++k) {
                writeExr(dir / (std::string("btf_") + kLookups[k].name + ".exr"), btfs[k]);
                writeExr(dir / (std::string("flat_reference_") + kLookups[k].name + ".exr"),
                         references[k]);
            }
            writeExr(dir / "flat_relief.exr", flat_ref);
            writeExr(dir / "flat_btf.exr", flat_image);
        }
    }

    // The mixed renderer's transition (fig. 5.7) at the middle view: lod biased as if the
    // object moved away, for the thesis's lookup and the hit lookup.
    nlohmann::json strip = nlohmann::json::array();
    {
        const Camera camera = makeCamera(package.info, orbit(a.views[image_view]));
        RenderSettings mixed = btf;
        mixed.mode = RenderMode::Mixed;
        for (float bias : {-1.5f, -0.5f, 0.5f, 1.5f}) {
            mixed.lod_bias = bias;
            char name[64];
            for (const Lookup& lookup : {kLookups[0], kLookups[2]}) {
                renderer.options().btf_frame = lookup.frame;
                renderer.options().btf_point = lookup.point;
                std::snprintf(name, sizeof(name), "mixed_%s_%+.1f.exr", lookup.name, double(bias));
                writeExr(a.out / "images" / name, curved.render(camera, mixed));
            }
            strip.push_back(bias);
        }
        renderer.options() = defaults;
    }

    // Frame times of the lookups (llvmpipe: compare them with each other only).
    nlohmann::json timing;
    {
        const Camera camera = makeCamera(package.info, orbit(a.views[image_view]));
        for (const Lookup& lookup : kLookups) {
            renderer.options().btf_frame = lookup.frame;
            renderer.options().btf_point = lookup.point;
            timing[lookup.name] = curved.time(camera, btf, 3).median_ms;
        }
        renderer.options() = defaults;
        timing["relief"] = curved.time(camera, relief, 3).median_ms;
    }

    nlohmann::json out;
    out["scene"] = a.scene.string();
    out["package"] = a.package.string();
    out["overrides"] = a.overrides;
    out["size"] = a.size;
    out["ss"] = a.ss;
    out["phi"] = a.phi;
    out["light"] = a.light;
    out["interp"] = a.interp;
    out["resolution"] = package.info.resolution;
    out["height_scale"] = base.heightScale();
    out["repeat"] = {base.repeat().x, base.repeat().y};
    out["blur_block"] = kBlurBlock;
    out["shell_margin"] = renderer.shellMargin();
    out["step_texels"] = defaults.step_texels;
    out["height_steps"] = defaults.height_steps;
    out["binary_steps"] = relief.binary_steps;
    out["volume_thickness"] = base.heightScale() * package.info.depth;
    out["distance"] = distance;
    out["flat_distance"] = flat_distance;
    out["flat_repeat"] = flat_repeat;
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
