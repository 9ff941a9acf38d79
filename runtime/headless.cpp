#include "runtime/headless.h"

#include "core/error.h"
#include "core/limits.h"
#include "core/log.h"
#include "core/relief_map.h"
#include "runtime/base_maps.h"
#include "runtime/gl_context.h"
#include "runtime/surface_renderers.h"
#include "runtime/textures.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace btf {

namespace {

// defaultOrbit and makeCamera for the package's base, parsed once by the caller
// (packageBase).
OrbitView orbitFor(const PackageInfo& info, const std::optional<BaseSurface>& base,
                   const ViewSpec& view, int repeat) {
    OrbitView o;
    o.theta = view.theta;
    o.phi = view.phi;
    if (base) {
        // The bounding sphere of the displaced surface spans 80% of half the image height.
        o.target = base->center();
        o.distance = view.distance.value_or(base->boundingRadius(std::max(info.depth, 0.0f)) /
                                            (0.8f * std::tan(0.5f * o.fovy)));
        if (!(o.distance > 0.0f) || !std::isfinite(o.distance))
            throw Error("--distance must be a finite value > 0");
        return o;
    }
    const float side = info.tiled ? float(std::max(repeat, 1)) : 1.0f;
    o.target = glm::vec3(0.5f * side, 0.5f * side, 0.5f * std::max(info.depth, 0.0f));
    // The patch's diagonal half-width spans 80% of half the image height.
    o.distance =
        view.distance.value_or(0.5f * side * std::sqrt(2.0f) / (0.8f * std::tan(0.5f * o.fovy)));
    if (!(o.distance > 0.0f) || !std::isfinite(o.distance))
        throw Error("--distance must be a finite value > 0");
    return o;
}

Camera cameraFor(const PackageInfo& info, const std::optional<BaseSurface>& base,
                 const ViewSpec& view, int repeat) {
    if (!kImageSide.admits(view.width) || !kImageSide.admits(view.height))
        throw Error("image size " + std::to_string(view.width) + "x" + std::to_string(view.height) +
                    " outside 1x1 .. " + std::to_string(kImageSide.max) + "x" +
                    std::to_string(kImageSide.max));
    if (!std::isfinite(view.theta) || !std::isfinite(view.phi) || view.theta < 0.0f ||
        view.theta >= 0.5f * kPi)
        throw Error("view theta must be in [0, 90) degrees");
    if (view.rectified) {
        if (base) throw Error("--rectified: a curved base has no rectified framing (use --view)");
        return rectifiedCamera(view.theta, view.phi, std::max(info.depth, 0.0f), info.tiled,
                               view.width, view.height);
    }
    return orbitCamera(orbitFor(info, base, view, repeat), view.width, view.height);
}

}  // namespace

OrbitView defaultOrbit(const PackageInfo& info, const ViewSpec& view, int repeat) {
    return orbitFor(info, packageBase(info), view, repeat);
}

Camera makeCamera(const PackageInfo& info, const ViewSpec& view, int repeat) {
    return cameraFor(info, packageBase(info), view, repeat);
}

HeadlessRenderer::HeadlessRenderer(const Package& package, bool debug_context) {
    context_ = std::make_unique<GlContext>(debug_context);
    Timer timer;
    textures_ = std::make_unique<PackageTextures>(package);
    glFinish();
    upload_seconds_ = timer.seconds();
    renderers_ = std::make_unique<SurfaceRenderers>(*textures_, packageBase(package.info));
    context_->checkErrors("uploading the package");
}

HeadlessRenderer::~HeadlessRenderer() {
    // GL objects go before the context, deleted in it.
    context_->makeCurrent();
    renderers_.reset();
    textures_.reset();
}

Camera HeadlessRenderer::camera(const ViewSpec& view, int repeat) const {
    return cameraFor(textures_->info(), renderers_->base(), view, repeat);
}

OrbitView HeadlessRenderer::orbit(const ViewSpec& view, int repeat) const {
    return orbitFor(textures_->info(), renderers_->base(), view, repeat);
}

const EnvironmentLighting* HeadlessRenderer::environment() const {
    return renderers_->environment();
}

CurvedRenderer* HeadlessRenderer::curved() {
    return renderers_->curved();
}

const FloatFramebuffer& HeadlessRenderer::draw(const Camera& camera,
                                               const RenderSettings& settings) {
    // Another renderer's context may have been made current on this thread since.
    context_->makeCurrent();
    return renderers_->draw(camera, settings);
}

Image HeadlessRenderer::render(const Camera& camera, const RenderSettings& settings) {
    const std::vector<float> rgba = draw(camera, settings).readRgba();
    context_->checkErrors("rendering");
    Image image(camera.width, camera.height, 4);
    image.data = rgba;
    return image;
}

FrameTiming HeadlessRenderer::time(const Camera& camera, const RenderSettings& settings, int frames,
                                   Image* image) {
    if (frames < 1) throw Error("--frames must be >= 1");
    // One untimed frame first: program compilation and driver warm-up are not frame time.
    draw(camera, settings);
    glFinish();
    std::vector<double> ms;
    for (int n = 0; n < frames; ++n) {
        Timer timer;
        draw(camera, settings);
        glFinish();
        ms.push_back(1000.0 * timer.seconds());
    }
    context_->checkErrors("rendering");
    FrameTiming t;
    t.frames = frames;
    double sum = 0;
    for (double m : ms) sum += m;
    t.mean_ms = sum / double(frames);
    t.min_ms = *std::min_element(ms.begin(), ms.end());
    t.max_ms = *std::max_element(ms.begin(), ms.end());
    std::vector<double> sorted = ms;
    std::sort(sorted.begin(), sorted.end());
    t.median_ms = sorted[sorted.size() / 2];
    if (image) {
        image->width = camera.width;
        image->height = camera.height;
        image->channels = 4;
        image->data = renderers_->framebuffer()->readRgba();
    }
    return t;
}

}  // namespace btf
