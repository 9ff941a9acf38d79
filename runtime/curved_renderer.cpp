#include "runtime/curved_renderer.h"

#include "core/error.h"
#include "runtime/btf_renderer.h"
#include "runtime/surface_pass.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <optional>

namespace btf {
namespace {

struct ShellVertex {
    glm::vec3 position;  // world
    glm::vec2 uv;
};

// How far the flat triangles of `mesh` (vertices on the surface displaced to volume height
// h) fall inside that surface: the largest depth, along the surface normal, of the
// triangles' centroids and edge midpoints below the true surface point of the same (u, v).
// Those are where a triangle's chord error peaks for the smooth shapes here.
float chordError(const BaseSurface& base, const BaseMesh& mesh, float h) {
    float worst = 0.0f;
    for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
        const uint32_t a = mesh.indices[t], b = mesh.indices[t + 1], c = mesh.indices[t + 2];
        const glm::vec3 pa = base.displaced(mesh.uvs[a], h), pb = base.displaced(mesh.uvs[b], h),
                        pc = base.displaced(mesh.uvs[c], h);
        const glm::vec2 ua = mesh.uvs[a], ub = mesh.uvs[b], uc = mesh.uvs[c];
        const glm::vec3 points[4] = {(pa + pb + pc) / 3.0f, 0.5f * (pa + pb), 0.5f * (pb + pc),
                                     0.5f * (pc + pa)};
        const glm::vec2 uvs[4] = {(ua + ub + uc) / 3.0f, 0.5f * (ua + ub), 0.5f * (ub + uc),
                                  0.5f * (uc + ua)};
        for (int n = 0; n < 4; ++n) {
            const BaseFrame f = base.frame(uvs[n]);
            const glm::vec3 surface = f.position + base.heightScale() * h * f.normal;
            worst = std::max(worst, glm::dot(surface - points[n], f.normal));
        }
    }
    return worst;
}

}  // namespace

CurvedRenderer::CurvedRenderer(const PackageTextures& textures, const BaseSurface& base)
    : textures_(textures), base_(base) {
    if (!base.curved()) throw Error("curved renderer: the base is flat");
    // Checked first: a package with too many levels fails before any GL object exists.
    std::optional<BtfUniforms> btf_block;
    if (textures.hasBtf()) btf_block = btfUniforms(textures, "curved renderer");
    maps_ = std::make_unique<BaseMaps>(base);
    // Compile now, before the raw GL objects below exist: errors surface at construction.
    program({"CURVED_RELIEF"});

    // The shell: the top of the volume, pushed out by 1.5 x the chord error (the error
    // estimate samples a few points per triangle; the factor covers the peaks between them)
    // plus a hair for rounding, so that no ray into the volume misses the polygons.
    const float depth = std::max(textures.info().depth, 0.0f);
    const glm::vec2 repeat = base.repeat();
    const BaseMesh mesh = base.tessellate(int(repeat.x) * kShellSegmentsPerTile,
                                          int(repeat.y) * kShellSegmentsPerTile);
    const float k = base.heightScale();
    shell_margin_ = 1.5f * chordError(base, mesh, depth) + 1e-5f * base.boundingRadius(depth);
    shell_height_ = depth + shell_margin_ / k;  // k > 0 for every curved shape
    std::vector<ShellVertex> vertices(mesh.uvs.size());
    for (size_t n = 0; n < vertices.size(); ++n)
        vertices[n] = {base.displaced(mesh.uvs[n], shell_height_), mesh.uvs[n]};
    shell_ = std::make_unique<GlMesh>(
        vertices, mesh.indices,
        std::initializer_list<VertexAttribute>{{3, GLuint(offsetof(ShellVertex, position))},
                                               {2, GLuint(offsetof(ShellVertex, uv))}});

    glCreateBuffers(1, &frame_buffer_);
    glNamedBufferStorage(frame_buffer_, sizeof(FrameUniforms), nullptr, GL_DYNAMIC_STORAGE_BIT);
    glCreateBuffers(1, &curved_buffer_);
    glNamedBufferStorage(curved_buffer_, sizeof(CurvedUniforms), nullptr, GL_DYNAMIC_STORAGE_BIT);
    if (btf_block) {
        glCreateBuffers(1, &btf_buffer_);
        glNamedBufferStorage(btf_buffer_, sizeof(BtfUniforms), &*btf_block, 0);
    }
}

CurvedRenderer::~CurvedRenderer() {
    programs_.clear();
    if (btf_buffer_) glDeleteBuffers(1, &btf_buffer_);
    glDeleteBuffers(1, &curved_buffer_);
    glDeleteBuffers(1, &frame_buffer_);
}

const GlProgram& CurvedRenderer::program(const std::vector<std::string>& defines) {
    std::string key;
    for (const std::string& d : defines) key += "|" + d;
    auto it = programs_.find(key);
    if (it == programs_.end()) {
        std::vector<std::string> all = textureUnitDefines();
        const std::vector<std::string> maps = baseMapUnitDefines();
        all.insert(all.end(), maps.begin(), maps.end());
        all.insert(all.end(), defines.begin(), defines.end());
        it = programs_.emplace(key, GlProgram::graphics("curved.vert", "curved.frag", all)).first;
    }
    return it->second;
}

void CurvedRenderer::draw(const Camera& camera, const RenderSettings& settings) {
    std::vector<std::string> defines;
    if (settings.mode == RenderMode::Relief) {
        defines.push_back("CURVED_RELIEF");
    } else {
        defines.push_back(settings.mode == RenderMode::Mixed ? "CURVED_MIXED" : "CURVED_BTF");
        if (settings.mode == RenderMode::Btf && options_.flat_reference)
            defines.push_back("CURVED_FLAT_REFERENCE");
        defines.push_back(interpolationDefine(settings.interpolation));
    }
    if (!(options_.step_texels > 0.0f) || !std::isfinite(options_.step_texels) ||
        options_.height_steps < 1)
        throw Error("curved renderer: step texels must be > 0 and height steps >= 1");
    const GlProgram& prog = program(defines);

    FrameUniforms frame = frameUniforms(textures_, camera, settings);
    frame.volume.y = 0.0f;  // no patch: the height field wraps around the base
    CurvedUniforms curved{};
    curved.base = glm::vec4(base_.repeat(), base_.heightScale(), shell_height_);
    curved.march = glm::vec4(options_.step_texels, float(options_.height_steps), 0.0f, 0.0f);
    curved.options = glm::ivec4(
        base_.shape() == BaseShape::Sphere ? 1 : 0, options_.btf_frame == BtfFrame::Hit ? 1 : 0,
        options_.scale_at_height ? 1 : 0, options_.btf_point == BtfPoint::Hit ? 1 : 0);
    glNamedBufferSubData(frame_buffer_, 0, sizeof(FrameUniforms), &frame);
    glNamedBufferSubData(curved_buffer_, 0, sizeof(CurvedUniforms), &curved);
    glBindBufferBase(GL_UNIFORM_BUFFER, kFrameBlockBinding, frame_buffer_);
    glBindBufferBase(GL_UNIFORM_BUFFER, kCurvedBlockBinding, curved_buffer_);
    if (btf_buffer_) glBindBufferBase(GL_UNIFORM_BUFFER, kBtfBlockBinding, btf_buffer_);
    textures_.bind();
    maps_->bind();
    prog.use();
    glViewport(0, 0, camera.width, camera.height);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    // Rays enter the volume through the shell's front faces only (the camera is outside).
    glEnable(GL_CULL_FACE);
    glCullFace(GL_BACK);
    glFrontFace(GL_CCW);
    shell_->draw();
    glDisable(GL_CULL_FACE);
}

}  // namespace btf
