#include "synth/mesh.h"

#include "core/error.h"
#include "synth/embree_device.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace btf {
namespace {

constexpr float kInfinity = std::numeric_limits<float>::infinity();

// Overlap of consecutive tile segments of a tiled query, in ray parameter: a hit on a tile
// edge is then found by one of the two segments even after the rounding of the translated
// origin (coordinates stay within a few units, float spacing ~5e-7 there).
constexpr float kSegmentOverlap = 1e-5f;

unsigned attachTriangles(RTCScene scene, const std::vector<float>& vertices,
                         const std::vector<uint32_t>& triangles, const char* what) {
    RTCDevice device = embreeDevice();
    RTCGeometry geometry = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    const size_t vertex_count = vertices.size() / 3, triangle_count = triangles.size() / 3;
    // Embree owns (and pads) these copies; ours stay for normals and heights.
    auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(
        geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), vertex_count));
    auto* ib = static_cast<uint32_t*>(
        rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                3 * sizeof(uint32_t), triangle_count));
    checkEmbree(what);
    if (!vb || !ib) throw Error(std::string("Embree could not allocate the ") + what);
    std::copy(vertices.begin(), vertices.end(), vb);
    std::copy(triangles.begin(), triangles.end(), ib);
    rtcCommitGeometry(geometry);
    const unsigned id = rtcAttachGeometry(scene, geometry);
    rtcReleaseGeometry(geometry);
    checkEmbree(what);
    return id;
}

}  // namespace

HeightFieldMesh::HeightFieldMesh(const Image& height, float depth, bool tiled)
    : width_(height.width), height_(height.height), tiled_(tiled), depth_(depth) {
    if (height.channels != 1)
        throw Error("height map must have 1 channel, has " + std::to_string(height.channels));
    if (!(depth >= 0.0f) || !std::isfinite(depth)) throw Error("depth must be finite and >= 0");
    if (tiled ? (width_ < 1 || height_ < 1) : (width_ < 2 || height_ < 2))
        throw Error("height map of " + std::to_string(width_) + " x " + std::to_string(height_) +
                    " samples is too small (a non-tiled surface needs at least 2 x 2)");

    buildVertices(height);
    buildSurfaceTriangles();
    if (!tiled) buildWalls();
    buildBvh();
}

void HeightFieldMesh::buildVertices(const Image& height) {
    const bool tiled = tiled_;
    const float depth = depth_;
    // Vertex (i, k) of the grid: column i along u, row k counted from v = 0 (README.md, "Surface").
    cells_u_ = tiled ? width_ : width_ - 1;
    cells_v_ = tiled ? height_ : height_ - 1;
    vertex_columns_ = cells_u_ + 1;
    const int vertex_rows = cells_v_ + 1;
    vertices_.resize(size_t(vertex_columns_) * vertex_rows * 3);
    min_h_ = kInfinity;
    max_h_ = -kInfinity;
    for (int k = 0; k < vertex_rows; ++k) {
        // Sample row j sits at v = 1 - j / (H - 1) (tiled: 1 - j / H, wrapping at H).
        const int j = tiled ? (height_ - k) % height_ : height_ - 1 - k;
        for (int i = 0; i < vertex_columns_; ++i) {
            const float h = height.at(tiled ? i % width_ : i, j) * depth;
            float* p = &vertices_[(size_t(k) * vertex_columns_ + i) * 3];
            p[0] = float(i) / float(cells_u_);
            p[1] = float(k) / float(cells_v_);
            p[2] = h;
            min_h_ = std::min(min_h_, h);
            max_h_ = std::max(max_h_, h);
        }
    }
    if (!std::isfinite(min_h_) || !std::isfinite(max_h_))
        throw Error("height map holds non-finite values");
}

void HeightFieldMesh::buildSurfaceTriangles() {
    // Two triangles per cell, diagonal (0,0)-(1,1), counter-clockwise seen from above:
    // primitive 2c is (0,0),(1,0),(1,1) (fu >= fv), 2c+1 is (0,0),(1,1),(0,1) (fu < fv).
    surface_triangles_.reserve(size_t(cells_u_) * cells_v_ * 6);
    for (int k = 0; k < cells_v_; ++k) {
        for (int i = 0; i < cells_u_; ++i) {
            const uint32_t c00 = uint32_t(k * vertex_columns_ + i), c10 = c00 + 1;
            const uint32_t c01 = c00 + uint32_t(vertex_columns_), c11 = c01 + 1;
            surface_triangles_.insert(surface_triangles_.end(), {c00, c10, c11, c00, c11, c01});
        }
    }
}

void HeightFieldMesh::buildWalls() {
    // Side walls of the solid block: per border segment a vertical quad from h = 0 up to the
    // border profile, split in two; triangles of zero area (zero height) are left out.
    auto addFace = [&](WallFace face, auto vertexIndex, int count) {
        const uint32_t base = uint32_t(wall_vertices_.size() / 3);
        for (int s = 0; s < count; ++s) {
            const float* p = &vertices_[size_t(vertexIndex(s)) * 3];
            wall_vertices_.insert(wall_vertices_.end(), {p[0], p[1], 0.0f, p[0], p[1], p[2]});
        }
        for (int s = 0; s + 1 < count; ++s) {
            const uint32_t b0 = base + 2 * s, t0 = b0 + 1, b1 = b0 + 2, t1 = b0 + 3;
            const float z0 = wall_vertices_[t0 * 3 + 2], z1 = wall_vertices_[t1 * 3 + 2];
            if (z0 > 0.0f) {
                wall_triangles_.insert(wall_triangles_.end(), {b0, t0, t1});
                wall_face_.push_back(face);
            }
            if (z1 > 0.0f) {
                wall_triangles_.insert(wall_triangles_.end(), {b0, t1, b1});
                wall_face_.push_back(face);
            }
        }
    };
    const int cols = vertex_columns_, rows = cells_v_ + 1;
    addFace(
        WallFace::U0, [&](int s) { return s * cols; }, rows);
    addFace(
        WallFace::U1, [&](int s) { return s * cols + cols - 1; }, rows);
    addFace(
        WallFace::V0, [&](int s) { return s; }, cols);
    addFace(
        WallFace::V1, [&](int s) { return (rows - 1) * cols + s; }, cols);
}

void HeightFieldMesh::buildBvh() {
    const bool tiled = tiled_;
    // Queries stop outside the slab that holds geometry; the margin covers the rounding of
    // hit points (float spacing at |h| <= 1 + depth).
    const float margin = 1e-5f * (1.0f + depth_);
    slab_low_ = (tiled ? min_h_ : 0.0f) - margin;
    slab_high_ = max_h_ + margin;

    scene_ = rtcNewScene(embreeDevice());
    checkEmbree("rtcNewScene");
    // Robust traversal and intersection: primary rays at pixel centres run exactly along
    // mesh edges (e.g. 32 pixels over 9 samples), and the non-robust path lets such rays
    // slip between two triangles (trace_test's coverage test fails without it); correct
    // coverage is worth its slower traversal.
    rtcSetSceneFlags(scene_, RTC_SCENE_FLAG_ROBUST);
    rtcSetSceneBuildQuality(scene_, RTC_BUILD_QUALITY_HIGH);
    surface_geometry_ =
        attachTriangles(scene_, vertices_, surface_triangles_, "height-field triangles");
    if (!wall_triangles_.empty())
        wall_geometry_ = attachTriangles(scene_, wall_vertices_, wall_triangles_, "side walls");
    rtcCommitScene(scene_);
    checkEmbree("building the BVH");
}

HeightFieldMesh::~HeightFieldMesh() {
    if (scene_) rtcReleaseScene(scene_);
}

float HeightFieldMesh::surfaceHeight(float u, float v) const {
    const float x = std::clamp(u, 0.0f, 1.0f) * float(cells_u_);
    const float y = std::clamp(v, 0.0f, 1.0f) * float(cells_v_);
    const int i = std::min(int(x), cells_u_ - 1), k = std::min(int(y), cells_v_ - 1);
    const float fu = x - float(i), fv = y - float(k);
    auto z = [&](int di, int dk) {
        return vertices_[(size_t(k + dk) * vertex_columns_ + i + di) * 3 + 2];
    };
    const float h00 = z(0, 0), h10 = z(1, 0), h01 = z(0, 1), h11 = z(1, 1);
    return fu >= fv ? h00 + fu * (h10 - h00) + fv * (h11 - h10)
                    : h00 + fv * (h01 - h00) + fu * (h11 - h01);
}

bool HeightFieldMesh::clipToSlab(const glm::vec3& o, const glm::vec3& d, float* tnear,
                                 float* tfar) const {
    if (d.z == 0.0f) return o.z >= slab_low_ && o.z <= slab_high_ && *tnear <= *tfar;
    float t0 = (slab_low_ - o.z) / d.z, t1 = (slab_high_ - o.z) / d.z;
    if (t0 > t1) std::swap(t0, t1);
    *tnear = std::max(*tnear, t0);
    *tfar = std::min(*tfar, t1);
    return *tnear <= *tfar;
}

void HeightFieldMesh::fillHit(const RTCRayHit& rh, MeshHit* hit) const {
    const glm::vec3 d(rh.ray.dir_x, rh.ray.dir_y, rh.ray.dir_z);
    hit->t = rh.ray.tfar;
    if (rh.hit.geomID == surface_geometry_)
        fillSurfaceHit(rh, hit);
    else
        fillWallHit(rh, hit);
    hit->back_face = glm::dot(d, hit->normal) > 0.0f;
}

void HeightFieldMesh::fillSurfaceHit(const RTCRayHit& rh, MeshHit* hit) const {
    const unsigned cell = rh.hit.primID / 2;
    const int i = int(cell % unsigned(cells_u_)), k = int(cell / unsigned(cells_u_));
    // Embree's barycentrics weight vertices 1 and 2 of the triangle; map them to the
    // cell's local (fu, fv) (see the triangle order above).
    float fu, fv;
    if (rh.hit.primID % 2 == 0) {
        fu = rh.hit.u + rh.hit.v;
        fv = rh.hit.v;
    } else {
        fu = rh.hit.u;
        fv = rh.hit.u + rh.hit.v;
    }
    fu = std::clamp(fu, 0.0f, 1.0f);
    fv = std::clamp(fv, 0.0f, 1.0f);
    const uint32_t* tri = &surface_triangles_[size_t(rh.hit.primID) * 3];
    const glm::vec3 p0(vertices_[tri[0] * 3], vertices_[tri[0] * 3 + 1], vertices_[tri[0] * 3 + 2]);
    const glm::vec3 p1(vertices_[tri[1] * 3], vertices_[tri[1] * 3 + 1], vertices_[tri[1] * 3 + 2]);
    const glm::vec3 p2(vertices_[tri[2] * 3], vertices_[tri[2] * 3 + 1], vertices_[tri[2] * 3 + 2]);
    hit->position = p0 + rh.hit.u * (p1 - p0) + rh.hit.v * (p2 - p0);
    hit->uv = {(float(i) + fu) / float(cells_u_), (float(k) + fv) / float(cells_v_)};
    hit->position.x = hit->uv.x;
    hit->position.y = hit->uv.y;
    // Counter-clockwise seen from above, so this faces +z; never degenerate (every
    // triangle spans half a cell in u, v).
    hit->normal = glm::normalize(glm::cross(p1 - p0, p2 - p0));
    hit->wall = WallFace::None;
}

void HeightFieldMesh::fillWallHit(const RTCRayHit& rh, MeshHit* hit) const {
    const glm::vec3 d(rh.ray.dir_x, rh.ray.dir_y, rh.ray.dir_z);
    const WallFace face = wall_face_[rh.hit.primID];
    const glm::vec3 o(rh.ray.org_x, rh.ray.org_y, rh.ray.org_z);
    glm::vec3 p = o + rh.ray.tfar * d;
    p.x = std::clamp(p.x, 0.0f, 1.0f);
    p.y = std::clamp(p.y, 0.0f, 1.0f);
    p.z = std::max(p.z, 0.0f);
    switch (face) {
        case WallFace::U0:
            p.x = 0.0f;
            hit->normal = {-1, 0, 0};
            break;
        case WallFace::U1:
            p.x = 1.0f;
            hit->normal = {1, 0, 0};
            break;
        case WallFace::V0:
            p.y = 0.0f;
            hit->normal = {0, -1, 0};
            break;
        default:
            p.y = 1.0f;
            hit->normal = {0, 1, 0};
            break;
    }
    hit->position = p;
    hit->uv = {p.x, p.y};
    hit->wall = face;
}

namespace {

// Walks the unit tiles the segment origin + t direction, t in [tnear, tfar], crosses
// (Amanatides & Woo 1987, "A Fast Voxel Traversal Algorithm for Ray Tracing", in 2D), calling
// call(origin in tile coordinates, t0, t1) per tile until one returns true.
template <typename Call>
bool walkTiles(const glm::vec3& origin, const glm::vec3& direction, float tnear, float tfar,
               Call call) {
    const glm::vec3 start = origin + tnear * direction;
    float a = std::floor(start.x), b = std::floor(start.y);
    const float step_a = direction.x > 0 ? 1.0f : -1.0f, step_b = direction.y > 0 ? 1.0f : -1.0f;
    float next_a = direction.x != 0 ? (a + (direction.x > 0 ? 1.0f : 0.0f) - origin.x) / direction.x
                                    : kInfinity;
    float next_b = direction.y != 0 ? (b + (direction.y > 0 ? 1.0f : 0.0f) - origin.y) / direction.y
                                    : kInfinity;
    const float delta_a = direction.x != 0 ? 1.0f / std::abs(direction.x) : kInfinity;
    const float delta_b = direction.y != 0 ? 1.0f / std::abs(direction.y) : kInfinity;
    float t = tnear;
    for (int crossing = 0; crossing < HeightFieldMesh::kMaxTileCrossings; ++crossing) {
        const float t_exit = std::min({next_a, next_b, tfar});
        const glm::vec3 local = origin - glm::vec3(a, b, 0.0f);
        const float t0 = crossing == 0 ? tnear : std::max(tnear, t - kSegmentOverlap);
        const float t1 = std::min(tfar, t_exit + kSegmentOverlap);
        if (call(local, t0, t1)) return true;
        if (t_exit >= tfar) return false;
        if (next_a < next_b) {
            a += step_a;
            t = next_a;
            next_a += delta_a;
        } else {
            b += step_b;
            t = next_b;
            next_b += delta_b;
        }
    }
    return false;
}

}  // namespace

template <bool kOcclusion>
bool HeightFieldMesh::query(const glm::vec3& origin, const glm::vec3& direction, float tnear,
                            float tfar, MeshHit* hit, std::vector<RecordedRay>* record) const {
    if (!clipToSlab(origin, direction, &tnear, &tfar)) return false;
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);

    // One Embree call over [t0, t1] with the origin shifted into tile (a, b).
    auto call = [&](const glm::vec3& o, float t0, float t1) -> bool {
        if (record) record->push_back({o, t0, direction, t1, kOcclusion});
        if constexpr (kOcclusion) {
            RTCRay ray;
            setRay(ray, o, direction, t0, t1);
            rtcOccluded1(scene_, &context, &ray);
            return ray.tfar < 0.0f;  // Embree sets tfar = -inf on occlusion
        } else {
            RTCRayHit rh;
            setRay(rh.ray, o, direction, t0, t1);
            rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
            rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
            rtcIntersect1(scene_, &context, &rh);
            if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return false;
            fillHit(rh, hit);
            return true;
        }
    };

    if (!tiled_) return call(origin, tnear, tfar);

    // Tiled: the hit point in the tile's own coordinates (the surface repeats).
    return walkTiles(origin, direction, tnear, tfar, [&](const glm::vec3& o, float t0, float t1) {
        if (!call(o, t0, t1)) return false;
        if constexpr (!kOcclusion) {
            hit->position.x = std::clamp(hit->position.x, 0.0f, 1.0f);
            hit->position.y = std::clamp(hit->position.y, 0.0f, 1.0f);
        }
        return true;
    });
}

bool HeightFieldMesh::intersect(const glm::vec3& origin, const glm::vec3& direction, float tnear,
                                float tfar, MeshHit* hit, std::vector<RecordedRay>* record) const {
    return query<false>(origin, direction, tnear, tfar, hit, record);
}

bool HeightFieldMesh::occluded(const glm::vec3& origin, const glm::vec3& direction, float tnear,
                               float tfar, std::vector<RecordedRay>* record) const {
    return query<true>(origin, direction, tnear, tfar, nullptr, record);
}

}  // namespace btf
