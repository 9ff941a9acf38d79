#include "runtime/surface_renderers.h"

#include "core/error.h"
#include "runtime/btf_renderer.h"
#include "runtime/curved_renderer.h"
#include "runtime/environment.h"
#include "runtime/gl_context.h"
#include "runtime/relief_renderer.h"
#include "runtime/textures.h"

#include <string>

namespace btf {
namespace {

// What BTF and mixed modes need of the package, checked here for the flat and the curved
// renderers alike.
void checkBtfSettings(const PackageTextures& textures, const RenderSettings& settings) {
    if (!textures.hasBtf())
        throw Error(std::string("--mode ") + toString(settings.mode) +
                    ": the package has no BTF parts");
    if (settings.interpolation == Interpolation::Fit && !textures.hasMeanFit())
        throw Error(
            "--interp fit needs a package with a fitted mean (btf:mean = fit), this one has "
            "btf:mean = " +
            std::string(toString(textures.info().mean)));
}

}  // namespace

SurfaceRenderers::SurfaceRenderers(const PackageTextures& textures,
                                   const std::optional<BaseSurface>& base)
    : textures_(textures), base_(base) {
    if (base_) {
        curved_ = std::make_unique<CurvedRenderer>(textures, *base_);
    } else {
        relief_ = std::make_unique<ReliefRenderer>(textures);
        if (textures.hasBtf()) btf_ = std::make_unique<BtfRenderer>(textures);
    }
}

SurfaceRenderers::~SurfaceRenderers() = default;

float SurfaceRenderers::lodDistanceUnit() const {
    return base_ ? base_->heightScale() : 1.0f;
}

const FloatFramebuffer& SurfaceRenderers::draw(const Camera& camera,
                                               const RenderSettings& settings) {
    if (!framebuffer_ || framebuffer_->width() != camera.width ||
        framebuffer_->height() != camera.height)
        framebuffer_ = std::make_unique<FloatFramebuffer>(camera.width, camera.height);
    framebuffer_->bind();
    glClearColor(0.0f, 0.0f, 0.0f, 0.0f);
    glClearDepth(1.0);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    if (settings.mode != RenderMode::Relief) checkBtfSettings(textures_, settings);
    if (settings.environment) {
        if (curved_)
            throw Error("--environment: curved bases are lit by the directional light only");
        if (!environment_) environment_ = std::make_unique<EnvironmentLighting>(textures_);
        environment_->update(settings.environment);
        environment_->bind(settings.directional);
    }
    if (curved_)
        curved_->draw(camera, settings);
    else if (settings.mode == RenderMode::Relief)
        relief_->draw(camera, settings);
    else
        btf_->draw(camera, settings);
    return *framebuffer_;
}

}  // namespace btf
