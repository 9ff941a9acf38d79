// btf-view: renders a package (README "Commands"). With --headless it draws one image through
// EGL (no display) and writes it, optionally timing N frames; without it, the interactive
// GLFW viewer (runtime/viewer/viewer.h).
#include "core/atomic_file.h"
#include "core/degrees.h"
#include "core/error.h"
#include "core/log.h"
#include "core/math.h"
#include "core/package.h"
#include "core/package_surface.h"
#include "runtime/environment.h"
#include "runtime/gl_context.h"
#include "runtime/headless.h"
#include "runtime/textures.h"
#include "runtime/viewer/viewer.h"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <array>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <optional>
#include <string>
#include <tuple>

namespace btf {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct Arguments {
    std::string package;
    bool headless = false;
    std::string output;
    std::string mode = toString(RenderSettings{}.mode);
    std::string interp = toString(RenderSettings{}.interpolation);
    std::string filter = toString(RenderSettings{}.weight_filter);
    std::string texture_filter = toString(RenderSettings{}.texture_filter);
    std::string view = "0,0";
    std::string light = "0,0";
    std::optional<float> distance;
    std::optional<float> lod;
    float lod_bias = 0.0f;
    std::string size;
    bool rectified = false;
    int frames = 0;
    std::string stats;
    bool no_shadows = false;
    bool show_lod = false;
    int cone_steps = RenderSettings{}.cone_steps, binary_steps = RenderSettings{}.binary_steps,
        shadow_steps = RenderSettings{}.shadow_steps;
    int repeat = 1;
    std::string components;
    bool debug = false;
    std::string screenshot;
    bool no_panel = false, no_vsync = false;
    bool quiet = false, verbose = false;
    std::string environment;  // FILE or "sky"
    std::string sun = "40,45";
    float turbidity = 3.0f;
    float env_rotation = 0.0f;
    bool no_light = false, background = false;
};

// "T,P" in degrees -> (theta, phi) in radians.
std::pair<float, float> parseDirection(const std::string& text, const char* flag, float max_theta) {
    const std::string usage =
        std::string(flag) + ": expected THETA,PHI in degrees (e.g. 30,45), got '" + text + "'";
    const auto angles = parseDegreePair(text);
    if (!angles) throw Error(usage);
    const auto [theta, phi] = *angles;
    if (!std::isfinite(theta) || !std::isfinite(phi) || theta < 0.0f || theta > max_theta)
        throw Error(std::string(flag) + ": theta must be in [0, " + std::to_string(int(max_theta)) +
                    "] degrees and phi finite, got '" + text + "'");
    // phi wraps into [0, 360) as btf-synth --image does, so the same pair means the same rays
    return {radians(theta), radians(wrapDegrees360(phi))};
}

std::pair<int, int> parseSize(const std::string& text) {
    const auto x = text.find('x');
    const std::string usage = "--size: expected WxH (e.g. 1024x768), got '" + text + "'";
    if (x == std::string::npos) throw Error(usage);
    try {
        size_t used_w = 0, used_h = 0;
        const int w = std::stoi(text.substr(0, x), &used_w);
        const int h = std::stoi(text.substr(x + 1), &used_h);
        if (used_w != x || used_h != text.size() - x - 1 || w < 1 || h < 1) throw Error(usage);
        return {w, h};
    } catch (const std::logic_error&) {
        throw Error(usage);
    }
}

// "Y,Cb,Cr" component counts, each >= 0.
std::array<int, 3> parseComponents(const std::string& text) {
    const std::string usage =
        "--components: expected Y,CB,CR counts (e.g. 8,2,2), got '" + text + "'";
    std::array<int, 3> n{};
    size_t start = 0;
    for (int c = 0; c < 3; ++c) {
        const size_t end = c < 2 ? text.find(',', start) : text.size();
        if (end == std::string::npos) throw Error(usage);
        try {
            size_t used = 0;
            n[size_t(c)] = std::stoi(text.substr(start, end - start), &used);
            if (used != end - start || n[size_t(c)] < 0) throw Error(usage);
        } catch (const std::logic_error&) {
            throw Error(usage);
        }
        start = end + 1;
    }
    return n;
}

double coverage(const Image& image) {
    double sum = 0;
    for (size_t t = 0; t < image.texelCount(); ++t) sum += image.data[t * 4 + 3];
    return image.texelCount() ? sum / double(image.texelCount()) : 0.0;
}

// Flags that belong to one of the two modes, and the output folders.
void validate(const Arguments& a) {
    if (!a.headless) {
        if (!a.output.empty())
            throw Error("-o needs --headless (the window writes --screenshot PATH)");
        if (!a.stats.empty()) throw Error("--stats needs --headless");
    } else {
        if (!a.screenshot.empty())
            throw Error("--screenshot is the window's; --headless writes -o");
        if (a.output.empty()) throw Error("--headless needs -o OUT.exr|png");
        requireOutputFolder(a.output, "-o");
    }
    if (!a.stats.empty()) requireOutputFolder(a.stats, "--stats");
    if (a.frames < 0) throw Error("--frames must be >= 0");
}

RenderSettings renderSettings(const Arguments& a) {
    RenderSettings settings;
    settings.mode = parseMode(a.mode);
    settings.interpolation = parseInterpolation(a.interp);
    settings.weight_filter = parseWeightFilter(a.filter);
    settings.texture_filter = parseTextureFilter(a.texture_filter);
    const auto [light_theta, light_phi] = parseDirection(a.light, "--light", 90.0f);
    settings.light = sphericalDirection(light_theta, light_phi);
    settings.lod = a.lod;
    settings.lod_bias = a.lod_bias;
    settings.shadows = !a.no_shadows;
    settings.show_lod = a.show_lod;
    settings.cone_steps = a.cone_steps;
    settings.binary_steps = a.binary_steps;
    settings.shadow_steps = a.shadow_steps;
    settings.repeat = a.repeat;
    if (!a.components.empty()) settings.components = parseComponents(a.components);
    if (!a.environment.empty()) {
        const auto [sun_theta, sun_phi] = parseDirection(a.sun, "--sun", 90.0f);
        settings.environment = viewEnvironment(a.environment, degrees(sun_theta), degrees(sun_phi),
                                               a.turbidity, a.env_rotation);
    } else if (a.no_light || a.background) {
        throw Error(std::string(a.no_light ? "--no-light" : "--background") +
                    " needs --environment");
    }
    settings.directional = !a.no_light;
    return settings;
}

int runWindow(const Arguments& a, const RenderSettings& settings) {
    ViewerOptions o;
    o.settings = settings;
    std::tie(o.view.theta, o.view.phi) = parseDirection(a.view, "--view", 89.0f);
    o.view.distance = a.distance;
    o.view.rectified = a.rectified;
    if (!a.size.empty()) std::tie(o.view.width, o.view.height) = parseSize(a.size);
    o.screenshot = a.screenshot;
    o.frames = a.frames;
    o.show_panel = !a.no_panel;
    o.vsync = !a.no_vsync;
    o.debug_context = a.debug;
    if (!a.environment.empty()) {
        o.environment = a.environment;
        std::tie(o.sun_theta, o.sun_phi) = parseDirection(a.sun, "--sun", 90.0f);
        o.turbidity = a.turbidity;
        o.env_rotation = radians(a.env_rotation);
    }
    return runViewer(a.package, o);
}

// The headless view: --view, --distance, --rectified and --size (default: the synthesizer's
// R x R when rectified), checked with --repeat before the GL context is made.
ViewSpec headlessView(const Arguments& a, const PackageInfo& info) {
    ViewSpec view;
    std::tie(view.theta, view.phi) = parseDirection(a.view, "--view", 89.0f);
    view.distance = a.distance;
    view.rectified = a.rectified;
    if (!a.size.empty()) {
        std::tie(view.width, view.height) = parseSize(a.size);
    } else if (a.rectified) {
        view.width = view.height = info.resolution;  // the synthesizer's image size
    }
    if (info.tiled ? a.repeat < 1 : a.repeat != 1)
        throw Error("--repeat: a non-tiled surface is one block (1); tiled ones take N >= 1");
    return view;
}

// Wall times of the headless run's steps, seconds.
struct HeadlessSeconds {
    double read_package = 0, setup = 0, render = 0;
};

// What --stats writes.
json statsJson(const Arguments& a, const RenderSettings& settings, const Camera& camera,
               HeadlessRenderer& renderer, const Image& image,
               const std::optional<FrameTiming>& timing, const HeadlessSeconds& seconds,
               double total_seconds) {
    json stats = {
        {"package", a.package},
        {"output", a.output},
        {"renderer", renderer.context().renderer()},
        {"gl_version", renderer.context().version()},
        {"egl_platform", renderer.context().platform()},
        {"mode", toString(settings.mode)},
        {"interp", toString(settings.interpolation)},
        {"components", {settings.components[0], settings.components[1], settings.components[2]}},
        {"filter", a.filter},
        {"texture_filter", a.texture_filter},
        {"view", a.view},
        {"light", a.light},
        {"rectified", a.rectified},
        {"width", camera.width},
        {"height", camera.height},
        {"coverage", coverage(image)},
        {"seconds",
         {{"read_package", seconds.read_package},
          {"context_upload_compile", seconds.setup},
          {"upload", renderer.uploadSeconds()},
          {"render", seconds.render},
          {"total", total_seconds}}},
        {"gpu_memory", textureJson(renderer.textures().textures())}};
    if (a.lod) stats["lod"] = *a.lod;
    if (const EnvironmentLighting* env = renderer.environment())
        stats["environment"] = {{"map", a.environment},
                                {"rotation_degrees", a.env_rotation},
                                {"directional_light", !a.no_light},
                                {"fold_ms", 1e3 * env->foldSeconds()},
                                {"folded_bytes", env->foldedBytes()}};
    if (a.distance) stats["distance"] = *a.distance;
    if (timing)
        stats["timing"] = {{"frames", timing->frames},       {"mean_ms", timing->mean_ms},
                           {"median_ms", timing->median_ms}, {"min_ms", timing->min_ms},
                           {"max_ms", timing->max_ms},       {"fps", timing->fps()}};
    return stats;
}

int runHeadless(const Arguments& a, const RenderSettings& requested) {
    Timer total;
    HeadlessSeconds seconds;
    // Relief rendering needs the surface parts only: the BTF parts are not even read. Stored
    // form: the parts stay in the codes the GPU takes (nothing here reconstructs on the CPU).
    const Package package = readPackage(
        a.package, requested.mode == RenderMode::Relief ? PackageParts::Surface : PackageParts::All,
        PackageForm::Stored);
    seconds.read_package = total.seconds();
    RenderSettings settings = requested;
    settings.mode = surfaceRenderMode(package.info, requested.mode);
    // The camera checks the view (size, theta, --distance) before any GL work is done.
    const Camera camera = makeCamera(package.info, headlessView(a, package.info), a.repeat);

    Timer setup;
    HeadlessRenderer renderer(package, a.debug);
    seconds.setup = setup.seconds();
    logVerbose("btf-view: " + renderer.context().renderer() + ", " + renderer.context().version());
    logVerbose(textureTable(renderer.textures().textures()));

    Image image;
    std::optional<FrameTiming> timing;
    Timer render_timer;
    if (a.frames > 0) {
        timing = renderer.time(camera, settings, a.frames, &image);
    } else {
        image = renderer.render(camera, settings);
    }
    seconds.render = render_timer.seconds();
    if (a.background) drawBackground(image, camera, *settings.environment);
    writeRadianceImage(a.output, image);
    if (timing)
        logInfo("btf-view: " + std::to_string(timing->frames) + " frames, mean " +
                std::to_string(timing->mean_ms) + " ms (" + std::to_string(timing->fps()) +
                " fps) at " + std::to_string(camera.width) + "x" + std::to_string(camera.height));
    if (!a.stats.empty()) {
        const json stats =
            statsJson(a, settings, camera, renderer, image, timing, seconds, total.seconds());
        writeTextAtomic(a.stats, stats.dump(2) + "\n");
    }
    return 0;
}

int run(const Arguments& a) {
    if (a.verbose) setLogLevel(LogLevel::Verbose);
    if (a.quiet) setLogLevel(LogLevel::Quiet);
    validate(a);
    const RenderSettings settings = renderSettings(a);
    return a.headless ? runHeadless(a, settings) : runWindow(a, settings);
}

}  // namespace
}  // namespace btf

int main(int argc, char** argv) {
    btf::Arguments a;
    CLI::App app{"btf-view: render a BTF package (relief, BTF or mixed; headless through EGL)"};
    app.add_option("package", a.package, "NAME.btf.exr package (btf-synth)")->required();
    app.add_flag("--headless", a.headless, "render without a display (EGL) and write -o");
    app.add_option("-o,--output", a.output,
                   "image to write: .exr (RGBA float, A = coverage) or .png");
    app.add_option("--mode", a.mode, "relief | btf | mixed (default mixed)");
    app.add_option("--interp", a.interp,
                   "BTF direction interpolation: nearest | mean | full | fit");
    app.add_option("--filter", a.filter, "weight-map filter: nearest (the pyramid's) | linear");
    app.add_option("--texture-filter", a.texture_filter,
                   "relief Ta/Td/Ts: none (finest texels) | mipmap (trilinear)");
    app.add_option("--view", a.view, "view direction THETA,PHI in degrees (default 0,0)");
    app.add_option("--light", a.light, "light direction THETA,PHI in degrees (default 0,0)");
    app.add_option("--distance", a.distance,
                   "orbit camera distance to the centre (unit-square units; world units for a "
                   "curved base); sets the lod unless --lod");
    app.add_option("--lod", a.lod,
                   "force this level of detail everywhere (the camera stays at --distance)");
    app.add_option("--lod-bias", a.lod_bias, "added to the distance-based level of detail");
    app.add_option("--size", a.size, "image size WxH (default 512x512; --rectified: RxR)");
    app.add_flag("--rectified", a.rectified, "the synthesizer's rectified framing for --view");
    app.add_option("--frames", a.frames, "time this many frames (glFinish after each)");
    app.add_option("--stats", a.stats, "write timings, sizes and GPU memory as JSON");
    app.add_flag("--no-shadows", a.no_shadows, "no shadow rays (relief)");
    app.add_flag("--show-lod", a.show_lod, "false-colour level of detail instead of radiance");
    app.add_option("--cone-steps", a.cone_steps, "relaxed cone steps per primary ray (1024)");
    app.add_option("--binary-steps", a.binary_steps, "binary search steps (16)");
    app.add_option("--shadow-steps", a.shadow_steps, "relaxed cone steps per shadow ray (1024)");
    app.add_option("--repeat", a.repeat, "tiled surfaces: draw N x N tiles (1)");
    app.add_option("--components", a.components,
                   "component preset Y,CB,CR: sum at most this many eigen-ABRDFs (e.g. 8,2,2)");
    app.add_option("--environment", a.environment,
                   "light with a sky too: a lat-long map FILE (.exr, .hdr) or 'sky' (Preetham)");
    app.add_option("--sun", a.sun, "sky: sun direction THETA,PHI in degrees (default 40,45)");
    app.add_option("--turbidity", a.turbidity, "sky: turbidity, 2..10 (default 3)");
    app.add_option("--env-rotation", a.env_rotation, "turn the environment about +z (degrees)");
    app.add_flag("--no-light", a.no_light, "with --environment: the directional light off");
    app.add_flag("--background", a.background,
                 "with --environment: empty pixels show the sky (A = 1 there)");
    app.add_flag("--gl-debug", a.debug, "synchronous GL debug context");
    app.add_option("--screenshot", a.screenshot,
                   "window: after --frames frames (default 1) write the surface image "
                   "(.exr|.png, as --headless -o) and exit");
    app.add_flag("--no-panel", a.no_panel, "window: start with the panel hidden (key H)");
    app.add_flag("--no-vsync", a.no_vsync, "window: do not wait for vertical sync");
    app.add_flag("-q,--quiet", a.quiet, "errors only");
    app.add_flag("-v,--verbose", a.verbose, "more messages (GL renderer, texture table)");
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        return app.exit(e);
    }
    try {
        return btf::run(a);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "btf-view: %s\n", e.what());
        return 1;
    }
}
