#include "runtime/base_maps.h"

#include "core/error.h"
#include "runtime/gl_program.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdio>

namespace btf {
namespace {

std::string glErrorText(GLenum error) {
    char code[16];
    std::snprintf(code, sizeof(code), "0x%04X", unsigned(error));
    return code;
}

// One vertex of the texture-space pass (curved_maps.vert).
struct MapVertex {
    glm::vec2 uv;
    glm::vec3 normal;
    glm::vec3 tangent;
    glm::vec2 scale;
    glm::vec2 curvature;
};

}  // namespace

GlMesh::GlMesh(const void* vertices, size_t bytes, GLsizei stride,
               const std::vector<uint32_t>& indices,
               std::initializer_list<VertexAttribute> attributes)
    : index_count_(GLsizei(indices.size())) {
    glCreateBuffers(1, &vertex_buffer_);
    glNamedBufferStorage(vertex_buffer_, GLsizeiptr(bytes), vertices, 0);
    glCreateBuffers(1, &index_buffer_);
    glNamedBufferStorage(index_buffer_, GLsizeiptr(indices.size() * sizeof(uint32_t)),
                         indices.data(), 0);
    glCreateVertexArrays(1, &vao_);
    glVertexArrayVertexBuffer(vao_, 0, vertex_buffer_, 0, stride);
    glVertexArrayElementBuffer(vao_, index_buffer_);
    GLuint location = 0;
    for (const VertexAttribute& a : attributes) {
        glEnableVertexArrayAttrib(vao_, location);
        glVertexArrayAttribFormat(vao_, location, a.components, GL_FLOAT, GL_FALSE, a.offset);
        glVertexArrayAttribBinding(vao_, location, 0);
        ++location;
    }
}

GlMesh::~GlMesh() {
    glDeleteVertexArrays(1, &vao_);
    glDeleteBuffers(1, &index_buffer_);
    glDeleteBuffers(1, &vertex_buffer_);
}

void GlMesh::draw() const {
    glBindVertexArray(vao_);
    glDrawElements(GL_TRIANGLES, index_count_, GL_UNSIGNED_INT, nullptr);
    glBindVertexArray(0);
}

std::vector<std::string> baseMapUnitDefines() {
    return {"TEX_BASE_NORMAL " + std::to_string(kUnitBaseNormal),
            "TEX_BASE_TANGENT " + std::to_string(kUnitBaseTangent),
            "TEX_BASE_CURVATURE " + std::to_string(kUnitBaseCurvature)};
}

std::optional<BaseSurface> packageBase(const PackageInfo& info) {
    if (info.base_shape == BaseShape::Plane) return std::nullopt;
    return BaseSurface::fromPackage(info);
}

namespace {

std::vector<MapVertex> mapVertices(const BaseSurface& base, const BaseMesh& mesh) {
    std::vector<MapVertex> vertices(mesh.uvs.size());
    for (size_t n = 0; n < vertices.size(); ++n) {
        const glm::vec2 uv = mesh.uvs[n];
        const BaseFrame f = base.frame(uv);
        vertices[n] = {uv, f.normal, f.tangent, f.scale, base.curvature(uv)};
    }
    return vertices;
}

// The three RGBA32F maps, bilinear, wrapping in u and as `wrap_v` says in v.
void createMapTextures(GLuint (&textures)[3], int width, int height, GLint wrap_v) {
    glCreateTextures(GL_TEXTURE_2D, 3, textures);
    for (GLuint t : textures) {
        glTextureStorage2D(t, 1, GL_RGBA32F, width, height);
        glTextureParameteri(t, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
        glTextureParameteri(t, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
        glTextureParameteri(t, GL_TEXTURE_WRAP_S, GL_REPEAT);
        glTextureParameteri(t, GL_TEXTURE_WRAP_T, wrap_v);
    }
}

// The texture-space pass into `fbo`'s three maps; the caller's viewport is kept.
void drawMaps(GLuint fbo, GLuint ubo, const GlMesh& mesh, int width, int height) {
    const GlProgram program = GlProgram::graphics("curved_maps.vert", "curved_maps.frag");
    GLint old_viewport[4];
    glGetIntegerv(GL_VIEWPORT, old_viewport);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, fbo);
    glViewport(0, 0, width, height);
    const float zero[4] = {0.0f, 0.0f, 0.0f, 0.0f};
    for (int n = 0; n < 3; ++n) glClearNamedFramebufferfv(fbo, GL_COLOR, n, zero);
    glDisable(GL_DEPTH_TEST);
    glDisable(GL_CULL_FACE);
    glBindBufferBase(GL_UNIFORM_BUFFER, 0, ubo);
    program.use();
    mesh.draw();
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, 0);
    glViewport(old_viewport[0], old_viewport[1], old_viewport[2], old_viewport[3]);
}

}  // namespace

BaseMaps::BaseMaps(const BaseSurface& base, int texels_per_tile) {
    if (!base.curved()) throw Error("base maps: the base is flat");
    if (texels_per_tile < 2 || texels_per_tile > 1024)
        throw Error("base maps: texels per tile must be in 2..1024");
    const glm::vec2 repeat = base.repeat();
    width_ = int(repeat.x) * texels_per_tile;
    height_ = int(repeat.y) * texels_per_tile;

    // Two mesh quads per texel and axis: the rasterized frame follows the surface closely
    // enough that the texels' bilinear interpolation dominates the error.
    const BaseMesh mesh = base.tessellate(std::max(width_ / 2, 1), std::max(height_ / 2, 1));
    const GlMesh gl_mesh(mapVertices(base, mesh), mesh.indices,
                         {{2, GLuint(offsetof(MapVertex, uv))},
                          {3, GLuint(offsetof(MapVertex, normal))},
                          {3, GLuint(offsetof(MapVertex, tangent))},
                          {2, GLuint(offsetof(MapVertex, scale))},
                          {2, GLuint(offsetof(MapVertex, curvature))}});
    GLuint ubo = 0, fbo = 0;
    const glm::vec4 range(repeat, 0.0f, 0.0f);
    glCreateBuffers(1, &ubo);
    glNamedBufferStorage(ubo, sizeof(range), &range, 0);

    // u always wraps; v wraps on the torus, and stops at the sphere's poles.
    createMapTextures(textures_, width_, height_,
                      base.shape() == BaseShape::Torus ? GL_REPEAT : GL_CLAMP_TO_EDGE);
    glCreateFramebuffers(1, &fbo);
    const GLenum attachments[3] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1,
                                   GL_COLOR_ATTACHMENT2};
    for (int n = 0; n < 3; ++n) glNamedFramebufferTexture(fbo, attachments[n], textures_[n], 0);
    glNamedFramebufferDrawBuffers(fbo, 3, attachments);
    const GLenum status = glCheckNamedFramebufferStatus(fbo, GL_DRAW_FRAMEBUFFER);

    if (status == GL_FRAMEBUFFER_COMPLETE) drawMaps(fbo, ubo, gl_mesh, width_, height_);
    glDeleteFramebuffers(1, &fbo);
    glDeleteBuffers(1, &ubo);
    const GLenum error = glGetError();
    if (status != GL_FRAMEBUFFER_COMPLETE || error != GL_NO_ERROR) {
        glDeleteTextures(3, textures_);
        throw Error("base maps: " + (status != GL_FRAMEBUFFER_COMPLETE
                                         ? "framebuffer incomplete, status " + glErrorText(status)
                                         : "GL error " + glErrorText(error)));
    }
}

BaseMaps::~BaseMaps() {
    glDeleteTextures(3, textures_);
}

void BaseMaps::bind() const {
    glBindTextureUnit(kUnitBaseNormal, textures_[0]);
    glBindTextureUnit(kUnitBaseTangent, textures_[1]);
    glBindTextureUnit(kUnitBaseCurvature, textures_[2]);
}

std::vector<float> BaseMaps::read(int map) const {
    if (map < 0 || map > 2) throw Error("base maps: map index must be 0, 1 or 2");
    std::vector<float> texels(size_t(width_) * size_t(height_) * 4);
    glGetTextureImage(textures_[map], 0, GL_RGBA, GL_FLOAT, GLsizei(texels.size() * sizeof(float)),
                      texels.data());
    return texels;
}

}  // namespace btf
