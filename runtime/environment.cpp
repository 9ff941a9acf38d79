#include "runtime/environment.h"

#include "core/error.h"
#include "core/log.h"
#include "core/math.h"

#include <filesystem>

#include <string>

namespace btf {

std::vector<std::string> environmentDefines() {
    return {"ENVIRONMENT", "TEX_FOLDED " + std::to_string(kUnitFolded),
            "TEX_FOLDED_MEAN " + std::to_string(kUnitFoldedMean)};
}

std::shared_ptr<const Environment> viewEnvironment(const std::string& spec, float sun_theta,
                                                   float sun_phi, float turbidity, float rotation) {
    nlohmann::json slot = spec == "sky" ? nlohmann::json{{"generator", "sky"},
                                                         {"sun", {sun_theta, sun_phi}},
                                                         {"turbidity", turbidity}}
                                        : nlohmann::json{{"file", spec}};
    try {
        return std::make_shared<const Environment>(
            makeEnvironment(slot, std::filesystem::current_path(), radians(rotation)));
    } catch (const Error& e) {
        throw Error(std::string("--environment ") + spec + ": " + e.what());
    }
}

void drawBackground(Image& image, const Camera& camera, const Environment& environment) {
    for (int y = 0; y < image.height; ++y)
        for (int x = 0; x < image.width; ++x) {
            float* t = image.texel(x, y);
            if (t[3] > 0.0f) continue;
            // the pixel centre's ray, as relief_common.glsl windowRay (row 0 at the top)
            const glm::vec2 ndc(2.0f * (float(x) + 0.5f) / float(image.width) - 1.0f,
                                1.0f - 2.0f * (float(y) + 0.5f) / float(image.height));
            const glm::vec4 a = camera.inv_view_proj * glm::vec4(ndc, -1.0f, 1.0f);
            const glm::vec4 b = camera.inv_view_proj * glm::vec4(ndc, 1.0f, 1.0f);
            const glm::vec3 d = glm::normalize(glm::vec3(b) / b.w - glm::vec3(a) / a.w);
            const glm::vec3 l = environment.radiance(d);
            t[0] = l.x;
            t[1] = l.y;
            t[2] = l.z;
            t[3] = 1.0f;  // opaque: a picture, not a coverage mask
        }
}

namespace {

GLuint makeFloatTexture(int width, int height) {
    GLuint id = 0;
    glCreateTextures(GL_TEXTURE_2D, 1, &id);
    glTextureStorage2D(id, 1, GL_RGBA32F, width, height);
    glTextureParameteri(id, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTextureParameteri(id, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glTextureParameteri(id, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTextureParameteri(id, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    return id;
}

}  // namespace

EnvironmentLighting::EnvironmentLighting(const PackageTextures& textures) : textures_(textures) {
    for (int i = 0; i < kDirectionCount; ++i)
        uniforms_.direction[i] = glm::vec4(direction(i).vector(), 0.0f);
    glCreateBuffers(1, &block_);
    glNamedBufferStorage(block_, sizeof(EnvironmentUniforms), nullptr, GL_DYNAMIC_STORAGE_BIT);
    if (!textures.hasBtf()) return;
    const PackageLayout& layout = textures.layout();
    // A package without components still folds its mean: keep the levels map 1 x 1 then.
    folded_width_ = std::max(3 * layout.levels(), 1);
    folded_height_ = std::max(kDirectionCount * layout.groups, 1);
    folded_ = makeFloatTexture(folded_width_, folded_height_);
    folded_mean_ = makeFloatTexture(kDirectionCount, 2);
    std::vector<std::string> defines = textureUnitDefines();
    std::vector<std::string> levels = defines, mean = defines;
    levels.push_back("FOLD_LEVELS");
    mean.push_back("FOLD_MEAN");
    fold_levels_.emplace(GlProgram::compute("env_fold.comp", levels));
    fold_mean_.emplace(GlProgram::compute("env_fold.comp", mean));
}

EnvironmentLighting::~EnvironmentLighting() {
    glDeleteTextures(1, &folded_);
    glDeleteTextures(1, &folded_mean_);
    glDeleteBuffers(1, &block_);
}

size_t EnvironmentLighting::foldedBytes() const {
    return folded_ ? (size_t(folded_width_) * folded_height_ + 2 * kDirectionCount) * 16 : 0;
}

void EnvironmentLighting::update(const std::shared_ptr<const Environment>& environment) {
    if (!environment) throw Error("EnvironmentLighting: no environment");
    if (environment == current_ && environment->rotation() == current_rotation_) return;
    const float e0 = textures_.info().light_intensity;
    if (textures_.hasBtf() && !(e0 > 0.0f))
        throw Error(
            "--environment: the package was synthesized with light.intensity 0, so its BTF "
            "holds no reflectance to light with the environment");
    // The fold and the relief renderer's sky sum over the default set's 81 lights.
    if (!textures_.info().directionSet().isThesis())
        throw Error("--environment: folding a sky onto the direction set " +
                    textures_.info().directionSet().name() +
                    " is not supported (only the default ecke2012-81)");
    current_ = environment;
    current_rotation_ = environment->rotation();
    fold();
}

void EnvironmentLighting::fold() {
    Timer timer;
    irradiance_ = directionIrradiance(*current_);
    const float e0 = textures_.info().light_intensity;
    const float inv_e0 = e0 > 0.0f ? 1.0f / e0 : 0.0f;
    glm::vec3 total(0.0f);
    for (int i = 0; i < kDirectionCount; ++i) {
        uniforms_.irradiance[i] = glm::vec4(irradiance_[size_t(i)], 0.0f);
        total += irradiance_[size_t(i)];
    }
    uniforms_.total = glm::vec4(total * inv_e0, uniforms_.total.w);
    uniforms_.scale = glm::vec4(inv_e0, 0.0f, 0.0f, 0.0f);
    glNamedBufferSubData(block_, 0, sizeof(EnvironmentUniforms), &uniforms_);
    if (folded_) {
        const PackageLayout& layout = textures_.layout();
        glBindBufferBase(GL_UNIFORM_BUFFER, kEnvironmentBlockBinding, block_);
        textures_.bind();
        const glm::ivec4 shape(layout.levels(), layout.groups, layout.first_group[1],
                               layout.first_group[2]);
        const glm::ivec4 flags(textures_.hasMeanFit() ? 1 : 0, 0, 0, 0);
        for (GlProgram* program : {&*fold_levels_, &*fold_mean_}) {
            program->use();
            glUniform4iv(program->uniformLocation("fold_shape"), 1, &shape.x);
            glUniform4iv(program->uniformLocation("fold_flags"), 1, &flags.x);
        }
        fold_levels_->use();
        glBindImageTexture(0, folded_, 0, GL_FALSE, 0, GL_WRITE_ONLY, GL_RGBA32F);
        if (layout.groups > 0)
            glDispatchCompute(GLuint((folded_width_ + 7) / 8), GLuint((folded_height_ + 7) / 8), 1);
        fold_mean_->use();
        glBindImageTexture(0, folded_mean_, 0, GL_FALSE, 0, GL_WRITE_ONLY, GL_RGBA32F);
        glDispatchCompute(GLuint((kDirectionCount + 7) / 8), 1, 1);
        glMemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT);
        glUseProgram(0);
        glFinish();
    }
    fold_seconds_ = timer.seconds();
}

void EnvironmentLighting::bind(bool directional) {
    const float on = directional ? 1.0f : 0.0f;
    if (uniforms_.total.w != on) {
        uniforms_.total.w = on;
        glNamedBufferSubData(block_, offsetof(EnvironmentUniforms, total), sizeof(glm::vec4),
                             &uniforms_.total);
    }
    glBindBufferBase(GL_UNIFORM_BUFFER, kEnvironmentBlockBinding, block_);
    if (folded_) {
        glBindTextureUnit(GLuint(kUnitFolded), folded_);
        glBindTextureUnit(GLuint(kUnitFoldedMean), folded_mean_);
    }
}

}  // namespace btf
