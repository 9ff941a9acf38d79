// The height field as an Embree 3 triangle scene: exactly the triangulation of the README's
// "Surface" section (two triangles per cell, diagonal from corner (0,0) to (1,1), heights
// scaled by depth) plus, for a non-tiled surface, the four side walls of the solid block
// (README, "Surface").
//
// Coordinates are tangent space: x = u, y = v, z = h = height * depth, so the surface fills
// the unit square. A tiled surface repeats with period 1 in u and v: the mesh holds one tile
// and ray queries wrap, walking the tiles a ray crosses (a 2D DDA over the integer lattice)
// and tracing each segment in the tile's own coordinates. Every query is clipped to the slab
// [min height, max height] (0 instead of the min for a walled block), outside of which
// nothing can be hit; that bounds the walk for tiled surfaces and shortens shadow rays.
//
// Thread-safe after construction (Embree queries are).
#pragma once

#include "core/image.h"

#include <embree3/rtcore.h>
#include <glm/glm.hpp>

#include <cstdint>
#include <vector>

namespace btf {

// One Embree call as issued, for the benchmark's bare loop over the same rays.
struct RecordedRay {
    glm::vec3 origin;
    float tnear;
    glm::vec3 direction;
    float tfar;
    bool occlusion;  // rtcOccluded1 (else rtcIntersect1)
};

enum class WallFace : int8_t { None = -1, U0 = 0, U1 = 1, V0 = 2, V1 = 3 };

struct MeshHit {
    float t = 0;            // ray parameter (direction is unit, so a distance)
    glm::vec3 position{0};  // in tile coordinates: (u, v, h), inside the unit tile
    glm::vec3 normal{0};    // unit geometric normal, facing out of the solid
    glm::vec2 uv{0};        // texture coordinates (walls: clamped into [0, 1])
    WallFace wall = WallFace::None;
    bool back_face = false;  // the ray met the face from inside the solid
};

class HeightFieldMesh {
public:
    // height: 1 channel, W x H >= 2 x 2 (non-tiled) or >= 1 x 1 (tiled), values in [0, 1];
    // depth >= 0. Throws Error on bad input or an Embree failure.
    HeightFieldMesh(const Image& height, float depth, bool tiled);
    ~HeightFieldMesh();
    HeightFieldMesh(const HeightFieldMesh&) = delete;
    HeightFieldMesh& operator=(const HeightFieldMesh&) = delete;

    // Nearest hit of origin + t * direction (direction unit length) with t in [tnear, tfar].
    // `record`, when given, receives every Embree call made.
    bool intersect(const glm::vec3& origin, const glm::vec3& direction, float tnear, float tfar,
                   MeshHit* hit, std::vector<RecordedRay>* record = nullptr) const;
    // Whether anything lies on the segment.
    bool occluded(const glm::vec3& origin, const glm::vec3& direction, float tnear, float tfar,
                  std::vector<RecordedRay>* record = nullptr) const;

    bool tiled() const { return tiled_; }
    float depth() const { return depth_; }
    float minHeight() const { return min_h_; }  // volume heights (times depth)
    float maxHeight() const { return max_h_; }
    // All heights equal: nothing above the horizon can be occluded, nothing reflects onto
    // the surface.
    bool flat() const { return min_h_ == max_h_; }
    int samplesU() const { return width_; }
    int samplesV() const { return height_; }
    size_t surfaceTriangleCount() const { return surface_triangles_.size() / 3; }
    size_t wallTriangleCount() const { return wall_triangles_.size() / 3; }
    // Height at the triangulated surface (README, "Surface") for (u, v) in the tile.
    float surfaceHeight(float u, float v) const;
    // The surface grid: cells along u and v, and the volume height of vertex (i, k), column i
    // along u, row k counted from v = 0 (i in [0, cellsU()], k in [0, cellsV()]).
    int cellsU() const { return cells_u_; }
    int cellsV() const { return cells_v_; }
    float vertexHeight(int i, int k) const {
        return vertices_[(size_t(k) * vertex_columns_ + size_t(i)) * 3 + 2];
    }

    RTCScene scene() const { return scene_; }

    // A tiled ray that crosses more tiles than this is treated as escaping. A ray at angle
    // theta from the normal crosses about 1.4 tan(theta) (max height - min height) tiles, so
    // only near-horizontal bounce rays and views or lights within a few degrees of the horizon
    // over fields hundreds of tiles deep reach it.
    static constexpr int kMaxTileCrossings = 4096;

private:
    // The constructor's steps: the grid's vertices and height range, its two triangles per
    // cell, the side walls of a non-tiled block, and the Embree scene over them.
    void buildVertices(const Image& height);
    void buildSurfaceTriangles();
    void buildWalls();
    void buildBvh();
    // fillHit's two cases: the height-field triangles and the side walls.
    void fillSurfaceHit(const RTCRayHit& rh, MeshHit* hit) const;
    void fillWallHit(const RTCRayHit& rh, MeshHit* hit) const;

    template <bool kOcclusion>
    bool query(const glm::vec3& origin, const glm::vec3& direction, float tnear, float tfar,
               MeshHit* hit, std::vector<RecordedRay>* record) const;
    bool clipToSlab(const glm::vec3& origin, const glm::vec3& direction, float* tnear,
                    float* tfar) const;
    void fillHit(const RTCRayHit& ray_hit, MeshHit* hit) const;

    int width_ = 0, height_ = 0;  // samples
    int cells_u_ = 0, cells_v_ = 0;
    int vertex_columns_ = 0;  // vertices per row of the surface grid
    bool tiled_ = false;
    float depth_ = 0;
    float min_h_ = 0, max_h_ = 0;
    float slab_low_ = 0, slab_high_ = 0;  // query clip planes (with a rounding margin)
    std::vector<float> vertices_;         // surface grid vertices, xyz, Embree buffer layout
    std::vector<uint32_t> surface_triangles_;
    std::vector<float> wall_vertices_;
    std::vector<uint32_t> wall_triangles_;
    std::vector<WallFace> wall_face_;  // per wall triangle
    RTCScene scene_ = nullptr;
    unsigned surface_geometry_ = RTC_INVALID_GEOMETRY_ID;
    unsigned wall_geometry_ = RTC_INVALID_GEOMETRY_ID;
};

}  // namespace btf
