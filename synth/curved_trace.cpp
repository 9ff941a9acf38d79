// Embree ground truth of curved base surfaces (synth/curved_trace.h).
#include "synth/curved_trace.h"

#include "core/error.h"
#include "core/lighting.h"
#include "core/limits.h"
#include "core/relief_map.h"
#include "core/shared_glsl.h"
#include "synth/embree_device.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <type_traits>

namespace btf {
namespace {

constexpr float kInfinity = std::numeric_limits<float>::infinity();

// Owners of Embree handles, so that a throwing checkEmbree releases what was made so far.
struct SceneRelease {
    void operator()(RTCScene scene) const { rtcReleaseScene(scene); }
};
struct GeometryRelease {
    void operator()(RTCGeometry geometry) const { rtcReleaseGeometry(geometry); }
};
using ScenePtr = std::unique_ptr<std::remove_pointer_t<RTCScene>, SceneRelease>;
using GeometryPtr = std::unique_ptr<std::remove_pointer_t<RTCGeometry>, GeometryRelease>;

// One triangle-mesh scene over `positions` and `indices` (Embree keeps its own copies).
ScenePtr buildScene(const std::vector<glm::vec3>& positions, const std::vector<uint32_t>& indices,
                    const char* what) {
    RTCDevice device = embreeDevice();
    ScenePtr scene(rtcNewScene(device));
    checkEmbree("rtcNewScene");
    // Robust traversal: pixel-centre rays can run exactly along mesh edges (see synth/mesh.cpp).
    rtcSetSceneFlags(scene.get(), RTC_SCENE_FLAG_ROBUST);
    rtcSetSceneBuildQuality(scene.get(), RTC_BUILD_QUALITY_HIGH);
    GeometryPtr geometry(rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE));
    auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(geometry.get(), RTC_BUFFER_TYPE_VERTEX,
                                                           0, RTC_FORMAT_FLOAT3, 3 * sizeof(float),
                                                           positions.size()));
    auto* ib = static_cast<uint32_t*>(
        rtcSetNewGeometryBuffer(geometry.get(), RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                3 * sizeof(uint32_t), indices.size() / 3));
    checkEmbree(what);
    if (!vb || !ib) throw Error(std::string("Embree could not allocate the ") + what);
    for (size_t k = 0; k < positions.size(); ++k) {
        vb[3 * k] = positions[k].x;
        vb[3 * k + 1] = positions[k].y;
        vb[3 * k + 2] = positions[k].z;
    }
    std::copy(indices.begin(), indices.end(), ib);
    rtcCommitGeometry(geometry.get());
    rtcAttachGeometry(scene.get(), geometry.get());
    geometry.reset();  // the scene holds its own reference
    rtcCommitScene(scene.get());
    checkEmbree(what);
    return scene;
}

}  // namespace

CurvedTracer::CurvedTracer(const Scene& scene)
    : scene_(scene), base_(BaseSurface::fromScene(scene)) {
    if (!base_.curved())
        throw Error("curved trace: the scene's base is a plane (use the flat tracer)");
    // Every caller passes a loaded scene, whose height slot is 1 channel and at least 2 x 2.
    assert(scene.height.channels == 1 && scene.height.width >= 2 && scene.height.height >= 2);
    // Kept: the loader admits values up to 1e300, which overflow to inf as floats.
    if (!std::isfinite(scene.depth) || !std::isfinite(scene.light_intensity))
        throw Error("curved trace: depth and light.intensity must be finite");
    // The relief map's heights and slopes (tiled); its cone ratios are not needed here.
    slopes_ = buildReliefSurface(scene.height, scene.depth, true);
    samples_u_ = scene.height.width;
    samples_v_ = scene.height.height;
    const glm::ivec2 repeat(base_.repeat());
    const bool sphere = base_.shape() == BaseShape::Sphere;
    columns_ = samples_u_ * repeat.x;
    cell_rows_ = samples_v_ * repeat.y;
    rows_ = cell_rows_ + (sphere ? 1 : 0);  // the sphere keeps its north pole row
    if (size_t(columns_) * size_t(rows_) > (size_t(1) << 28))
        throw Error("curved trace: " + std::to_string(columns_) + " x " + std::to_string(rows_) +
                    " vertices is too many (height map size x base.params.repeat)");

    const std::vector<glm::vec3> shell = buildVertices();
    buildIndices();
    const float k = base_.heightScale();
    // The flat lift (rayLift) scaled to world units: hit points carry float rounding of the
    // world coordinates, |x| <= the bounding radius (about 1e-7 relative).
    ray_offset_ = glsl::rayLift(scene.depth) * std::max(k, base_.boundingRadius(0.0f));
    // Owned here until both are built: the destructor does not run for a throwing constructor.
    ScenePtr surface = buildScene(positions_, indices_, "displaced curved surface");
    ScenePtr volume_shell = buildScene(shell, indices_, "curved volume shell");
    surface_ = surface.release();
    shell_ = volume_shell.release();
}

// Vertex (column, row) of the displaced surface: position, shading normal and volume height;
// returns the volume shell's vertices (the base lifted by the full depth).
std::vector<glm::vec3> CurvedTracer::buildVertices() {
    const Scene& scene = scene_;
    const float k = base_.heightScale();
    const float scale_floor = 1e-6f * k;
    const size_t vertex_count = size_t(columns_) * size_t(rows_);
    positions_.resize(vertex_count);
    normals_.resize(vertex_count);
    heights_.resize(vertex_count);
    std::vector<glm::vec3> shell(vertex_count);
    for (int row = 0; row < rows_; ++row) {
        for (int column = 0; column < columns_; ++column) {
            // Sample (i, j) of the tiled map: u = i / W, v = 1 - j / H (period 1).
            const int i = column % samples_u_;
            const int j = (samples_v_ - row % samples_v_) % samples_v_;
            const glm::vec2 uv(float(column) / float(samples_u_), float(row) / float(samples_v_));
            const float h = scene.depth * slopes_.sampleHeight(i, j);
            const float h_u = slopes_.texels.at(i, j, kReliefSlopeU);
            const float h_v = slopes_.texels.at(i, j, kReliefSlopeV);
            const BaseFrame f = base_.frame(uv);
            const glm::vec2 kappa = base_.curvature(uv);
            const float lift = k * h;
            // Scaling factors at the vertex's height (header comment); the floor keeps the
            // sphere's poles (s_u = 0) and any over-deep relief on a concave side finite.
            const float su = std::max(f.scale.x * (1.0f + kappa.x * lift), scale_floor);
            const float sv = std::max(f.scale.y * (1.0f + kappa.y * lift), scale_floor);
            const glm::vec3 n =
                -(k * h_u / su) * f.tangent - (k * h_v / sv) * f.bitangent + f.normal;
            const size_t index = size_t(row) * size_t(columns_) + size_t(column);
            positions_[index] = f.position + lift * f.normal;
            normals_[index] = glm::normalize(n);  // |n| >= 1: its N component is 1
            heights_[index] = h;
            shell[index] = f.position + (k * scene.depth) * f.normal;
            max_h_ = std::max(max_h_, h);
        }
    }
    return shell;
}

void CurvedTracer::buildIndices() {
    // Cells (column, row) with corner (a, b) at vertex (column + a, row + b), wrapping in u
    // (and in v on the torus); two triangles along the diagonal (0, 0)-(1, 1).
    auto vertex = [&](int column, int row) {
        return uint32_t(size_t(row % rows_) * size_t(columns_) + size_t(column % columns_));
    };
    indices_.reserve(size_t(columns_) * size_t(cell_rows_) * 6);
    for (int row = 0; row < cell_rows_; ++row) {
        for (int column = 0; column < columns_; ++column) {
            const uint32_t c00 = vertex(column, row), c10 = vertex(column + 1, row);
            const uint32_t c01 = vertex(column, row + 1), c11 = vertex(column + 1, row + 1);
            indices_.insert(indices_.end(), {c00, c10, c11, c00, c11, c01});
        }
    }
}

CurvedTracer::~CurvedTracer() {
    if (surface_) rtcReleaseScene(surface_);
    if (shell_) rtcReleaseScene(shell_);
}

glm::ivec2 CurvedTracer::cellOf(uint32_t primitive, int* triangle) const {
    *triangle = int(primitive % 2);
    const uint32_t cell = primitive / 2;
    return {int(cell % uint32_t(columns_)), int(cell / uint32_t(columns_))};
}

std::optional<CurvedHit> CurvedTracer::intersect(const glm::vec3& origin,
                                                 const glm::vec3& direction, float tnear,
                                                 float tfar) const {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    RTCRayHit rh;
    setRay(rh.ray, origin, direction, tnear, tfar);
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(surface_, &context, &rh);
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return std::nullopt;

    int triangle = 0;
    const glm::ivec2 cell = cellOf(rh.hit.primID, &triangle);
    const uint32_t* corner = &indices_[size_t(rh.hit.primID) * 3];
    // Embree's barycentrics: P = (1 - b1 - b2) p0 + b1 p1 + b2 p2.
    const float b1 = std::clamp(rh.hit.u, 0.0f, 1.0f), b2 = std::clamp(rh.hit.v, 0.0f, 1.0f);
    const float b0 = std::max(1.0f - b1 - b2, 0.0f);
    // Local (fu, fv) in the cell: triangle 0 is (00, 10, 11), triangle 1 (00, 11, 01).
    const float fu = triangle == 0 ? b1 + b2 : b1;
    const float fv = triangle == 0 ? b2 : b1 + b2;

    CurvedHit hit;
    hit.t = rh.ray.tfar;
    hit.position = origin + hit.t * direction;
    hit.uv = {(float(cell.x) + fu) / float(samples_u_), (float(cell.y) + fv) / float(samples_v_)};
    hit.h = b0 * heights_[corner[0]] + b1 * heights_[corner[1]] + b2 * heights_[corner[2]];
    const glm::vec3 p0 = positions_[corner[0]], p1 = positions_[corner[1]],
                    p2 = positions_[corner[2]];
    const glm::vec3 face = glm::cross(p1 - p0, p2 - p0);
    const float face_length = glm::length(face);
    // A hit triangle has area (Embree skips degenerate ones); the fallback is for safety.
    hit.ng = face_length > 0.0f ? face / face_length : normals_[corner[0]];
    const glm::vec3 blend =
        b0 * normals_[corner[0]] + b1 * normals_[corner[1]] + b2 * normals_[corner[2]];
    const float blend_length = glm::length(blend);
    // Unit vertex normals less than 180 degrees apart never blend to zero; guard anyway.
    hit.ns = blend_length > 1e-12f ? blend / blend_length : hit.ng;
    hit.back_face = glm::dot(hit.ng, direction) > 0.0f;
    if (hit.back_face) hit.ns = -hit.ng;
    return hit;
}

float CurvedTracer::visibility(const CurvedHit& hit, const glm::vec3& light,
                               ShadowReach reach) const {
    if (!scene_.shadows) return 1.0f;
    if (hit.back_face) return 0.0f;
    // Light behind the hit triangle's own plane: the solid blocks it.
    if (glm::dot(hit.ng, light) <= 0.0f) return 0.0f;
    // Lift along the base normal (the volume's "up", as both relief renderers lift), keeping
    // the distance to the hit's own plane at ray_offset_; the 0.05 floor bounds the lift on
    // cliff faces.
    const glm::vec3 up = base_.frame(hit.uv).normal;
    const glm::vec3 origin =
        hit.position + up * (ray_offset_ / std::max(glm::dot(hit.ng, up), 0.05f));
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    float tfar = kInfinity;
    if (reach == ShadowReach::Volume) {
        // Where the ray leaves the volume through its top shell. A shell face met from
        // outside (the origin lies above the shell: a hit at the top height) or none at all
        // means the ray starts outside the volume: nothing of the relief lies toward l.
        RTCRayHit rh;
        setRay(rh.ray, origin, light, 0.0f, kInfinity);
        rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
        rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
        rtcIntersect1(shell_, &context, &rh);
        if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return 1.0f;
        // Embree's Ng is (p1 - p0) x (p2 - p0) for our winding: outward.
        const glm::vec3 ng(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z);
        if (glm::dot(ng, light) < 0.0f) return 1.0f;
        tfar = rh.ray.tfar;
    }
    RTCRay ray;
    setRay(ray, origin, light, 0.0f, tfar);
    rtcOccluded1(surface_, &context, &ray);
    return ray.tfar < 0.0f ? 0.0f : 1.0f;  // Embree sets tfar = -inf on occlusion
}

glm::vec3 CurvedTracer::radiance(const CurvedHit& hit, const glm::vec3& wo, const glm::vec3& light,
                                 ShadowReach reach) const {
    float ta[4] = {0, 0, 0, 0}, td[4] = {0, 0, 0, 0}, ts[4] = {0, 0, 0, 0};
    scene_.ambient.sample(hit.uv.x, hit.uv.y, true, ta);
    scene_.diffuse.sample(hit.uv.x, hit.uv.y, true, td);
    scene_.specular.sample(hit.uv.x, hit.uv.y, true, ts);
    float e0 = std::max(scene_.light_intensity, 0.0f);
    // Every reflectance carries max(n.l, 0): no light, no shadow ray.
    if (glm::dot(hit.ns, light) > 0.0f && e0 > 0.0f) e0 *= visibility(hit, light, reach);
    return shade(scene_.diffuse_model, scene_.specular_model, hit.ns, light, wo,
                 glm::vec3(ta[0], ta[1], ta[2]), glm::vec4(td[0], td[1], td[2], td[3]),
                 glm::vec4(ts[0], ts[1], ts[2], ts[3]), e0);
}

Image CurvedTracer::render(const CurvedCamera& camera, const glm::vec3& light_in,
                           const CurvedTraceOptions& options) const {
    if (!kImageSide.admits(camera.width) || !kImageSide.admits(camera.height))
        throw Error("curved trace: image size " + std::to_string(camera.width) + " x " +
                    std::to_string(camera.height) + " outside 1.." +
                    std::to_string(kImageSide.max));
    const int k = options.samples_per_axis;
    if (!kCurvedSamplesPerAxis.admits(k))
        throw Error("curved trace: samples per axis must be in " +
                    rangeText(kCurvedSamplesPerAxis) + ", got " + std::to_string(k));
    const float light_length = glm::length(light_in);
    if (!std::isfinite(light_length) || light_length <= 0.0f)
        throw Error("curved trace: the light direction must be finite and non-zero");
    const glm::vec3 light = light_in / light_length;
    const glm::dmat4 inverse(camera.inv_view_proj);
    const int w = camera.width, h = camera.height;

    Image image(w, h, 4);
    tbb::parallel_for(tbb::blocked_range<int>(0, h), [&](const tbb::blocked_range<int>& rows) {
        for (int row = rows.begin(); row < rows.end(); ++row) {
            for (int column = 0; column < w; ++column) {
                glm::vec3 sum(0.0f);
                int hits = 0;
                for (int b = 0; b < k; ++b) {
                    for (int a = 0; a < k; ++a) {
                        const double x =
                            2.0 * (double(column) + (double(a) + 0.5) / double(k)) / w - 1.0;
                        const double y =
                            1.0 - 2.0 * (double(row) + (double(b) + 0.5) / double(k)) / h;
                        const glm::dvec4 near_h = inverse * glm::dvec4(x, y, -1.0, 1.0);
                        const glm::dvec4 far_h = inverse * glm::dvec4(x, y, 1.0, 1.0);
                        // A singular or non-projective matrix gives w = 0: no ray.
                        if (!(std::abs(near_h.w) > 0.0) || !(std::abs(far_h.w) > 0.0)) continue;
                        const glm::dvec3 near_p = glm::dvec3(near_h) / near_h.w;
                        const glm::dvec3 far_p = glm::dvec3(far_h) / far_h.w;
                        const double length = glm::length(far_p - near_p);
                        if (!(length > 0.0) || !std::isfinite(length)) continue;
                        const glm::vec3 direction((far_p - near_p) / length);
                        const auto hit =
                            intersect(glm::vec3(near_p), direction, 0.0f, float(length));
                        if (!hit) continue;
                        sum += radiance(*hit, -direction, light, options.shadow_reach);
                        ++hits;
                    }
                }
                float* out = image.texel(column, row);
                if (hits > 0) {
                    out[0] = sum.x / float(hits);
                    out[1] = sum.y / float(hits);
                    out[2] = sum.z / float(hits);
                }
                out[3] = float(hits) / float(k * k);
            }
        }
    });
    return image;
}

}  // namespace btf
