// The Embree mesh against an independent brute-force ray / height-field intersection built
// straight from the README's Surface convention (double precision, every triangle and wall tested).
#include "synth/mesh.h"
#include "core/error.h"
#include "core/relief_map.h"
#include "synth/rng.h"

#include <gtest/gtest.h>

#include <cmath>
#include <optional>

namespace btf {
namespace {

Image randomField(int w, int h, uint64_t seed, float lo = 0.0f, float hi = 1.0f) {
    Image image(w, h, 1);
    Rng rng(seed, 0, 0, 0, 0);
    for (float& x : image.data) x = lo + (hi - lo) * rng.uniform();
    return image;
}

using Vec = glm::dvec3;

struct BruteHit {
    double t;
    Vec position;
    Vec normal;  // out of the solid
    WallFace wall;
    bool ambiguous;  // near an edge or another face at nearly the same t
};

struct Tri {
    Vec a, b, c;
    Vec normal;
    WallFace wall;
};

// The solid of the README's "Surface", triangle by triangle, for tile offset (du, dv).
std::vector<Tri> bruteTriangles(const Image& height, double depth, bool tiled, int du = 0,
                                int dv = 0) {
    const int w = height.width, h = height.height;
    const int cu = tiled ? w : w - 1, cv = tiled ? h : h - 1;
    // Sample (i, j) at u = i / (W - 1), v = 1 - j / (H - 1); tiled: i / W, 1 - j / H, wrapping.
    auto vertex = [&](int i, int k) {
        const int j = tiled ? ((h - k) % h + h) % h : h - 1 - k;
        const double z = double(height.at(tiled ? i % w : i, j)) * depth;
        return Vec(double(i) / cu + du, double(k) / cv + dv, z);
    };
    std::vector<Tri> tris;
    for (int k = 0; k < cv; ++k) {
        for (int i = 0; i < cu; ++i) {
            const Vec p00 = vertex(i, k), p10 = vertex(i + 1, k), p01 = vertex(i, k + 1),
                      p11 = vertex(i + 1, k + 1);
            tris.push_back(
                {p00, p10, p11, glm::normalize(glm::cross(p10 - p00, p11 - p00)), WallFace::None});
            tris.push_back(
                {p00, p11, p01, glm::normalize(glm::cross(p11 - p00, p01 - p00)), WallFace::None});
        }
    }
    if (!tiled) {
        auto wall = [&](WallFace face, Vec normal, auto at, int n) {
            for (int s = 0; s + 1 < n; ++s) {
                const Vec t0 = at(s), t1 = at(s + 1);
                const Vec b0(t0.x, t0.y, 0), b1(t1.x, t1.y, 0);
                tris.push_back({b0, t0, t1, normal, face});
                tris.push_back({b0, t1, b1, normal, face});
            }
        };
        wall(
            WallFace::U0, {-1, 0, 0}, [&](int s) { return vertex(0, s); }, h);
        wall(
            WallFace::U1, {1, 0, 0}, [&](int s) { return vertex(w - 1, s); }, h);
        wall(
            WallFace::V0, {0, -1, 0}, [&](int s) { return vertex(s, 0); }, w);
        wall(
            WallFace::V1, {0, 1, 0}, [&](int s) { return vertex(s, h - 1); }, w);
    }
    return tris;
}

// Moller & Trumbore 1997 in double; returns t and the smallest barycentric coordinate.
std::optional<std::pair<double, double>> hitTriangle(const Tri& tri, const Vec& o, const Vec& d) {
    const Vec e1 = tri.b - tri.a, e2 = tri.c - tri.a;
    const Vec p = glm::cross(d, e2);
    const double det = glm::dot(e1, p);
    if (std::abs(det) < 1e-14) return std::nullopt;  // parallel or degenerate (zero-height wall)
    const Vec s = o - tri.a;
    const double b1 = glm::dot(s, p) / det;
    const Vec q = glm::cross(s, e1);
    const double b2 = glm::dot(d, q) / det;
    const double t = glm::dot(e2, q) / det;
    if (b1 < 0 || b2 < 0 || b1 + b2 > 1 || t < 0) return std::nullopt;
    return std::pair{t, std::min({b1, b2, 1 - b1 - b2})};
}

std::optional<BruteHit> bruteIntersect(const std::vector<Tri>& tris, const Vec& o, const Vec& d) {
    std::optional<BruteHit> best;
    double second = 1e30;
    for (const Tri& tri : tris) {
        const auto h = hitTriangle(tri, o, d);
        if (!h) continue;
        // Edge hits within 1e-6 in barycentrics (1e-6 of a cell) are ambiguous between the
        // two triangles sharing the edge; either answer is right, so they are not compared.
        const bool near_edge = h->second < 1e-6;
        if (!best || h->first < best->t) {
            if (best) second = best->t;
            best = BruteHit{h->first, o + h->first * d, tri.normal, tri.wall, near_edge};
        } else {
            second = std::min(second, h->first);
        }
    }
    if (best && second - best->t < 1e-6) best->ambiguous = true;  // two faces meet the ray there
    return best;
}

glm::vec3 uniformSphere(Rng& rng) {
    const float z = 1.0f - 2.0f * rng.uniform();
    const float r = std::sqrt(std::max(0.0f, 1.0f - z * z));
    const float phi = 2.0f * 3.14159265f * rng.uniform();
    return {r * std::cos(phi), r * std::sin(phi), z};
}

// Tolerances: Embree intersects in float with coordinates of magnitude <= 2; its t and hit
// points carry a few float roundings of that size (~1e-6); 1e-5 leaves a margin of 10.
constexpr double kTolerance = 1e-5;

void compareWithBruteForce(const Image& height, float depth, bool tiled, int rays, uint64_t seed,
                           int* compared_hits) {
    const HeightFieldMesh mesh(height, depth, tiled);
    std::vector<Tri> tris;
    const int reach = tiled ? 2 : 0;
    for (int a = -reach; a <= reach; ++a)
        for (int b = -reach; b <= reach; ++b) {
            auto t = bruteTriangles(height, depth, tiled, a, b);
            tris.insert(tris.end(), t.begin(), t.end());
        }
    Rng rng(seed, 0, 0, 0, 0);
    int hits = 0;
    for (int n = 0; n < rays; ++n) {
        // Non-tiled: origins around and inside the block, any direction. Tiled: origins over
        // the centre tile, directions that stay within the 5 x 5 tiles the brute force holds.
        glm::vec3 o, d;
        if (tiled) {
            o = {rng.uniform(), rng.uniform(), depth * (0.2f + 1.0f * rng.uniform())};
            do d = uniformSphere(rng);
            while (std::abs(d.z) < 0.35f);  // horizontal reach <= 1.2 depth / 0.35 < 2 tiles
        } else {
            o = {-0.3f + 1.6f * rng.uniform(), -0.3f + 1.6f * rng.uniform(),
                 depth * 1.5f * rng.uniform()};
            d = uniformSphere(rng);
        }
        MeshHit hit;
        const bool embree = mesh.intersect(o, d, 0.0f, 1e30f, &hit);
        const auto brute = bruteIntersect(tris, Vec(o), Vec(d));
        if (brute && brute->ambiguous) continue;
        ASSERT_EQ(embree, brute.has_value())
            << "ray " << n << " o = (" << o.x << ", " << o.y << ", " << o.z << ") d = (" << d.x
            << ", " << d.y << ", " << d.z << ")";
        if (!embree) continue;
        ++hits;
        EXPECT_NEAR(hit.t, brute->t, kTolerance) << "ray " << n;
        // Tiled hits come back in the tile's own coordinates.
        const Vec p = brute->position;
        const Vec local =
            tiled ? Vec(p.x - std::floor(p.x + 1e-9), p.y - std::floor(p.y + 1e-9), p.z) : p;
        if (!tiled ||
            (local.x > 1e-5 && local.x < 1 - 1e-5 && local.y > 1e-5 && local.y < 1 - 1e-5)) {
            EXPECT_NEAR(hit.position.x, local.x, kTolerance) << "ray " << n;
            EXPECT_NEAR(hit.position.y, local.y, kTolerance) << "ray " << n;
        }
        EXPECT_NEAR(hit.position.z, local.z, kTolerance) << "ray " << n;
        EXPECT_EQ(hit.wall, brute->wall) << "ray " << n;
        // Normals: the brute force's face normal, in float (1e-5 as above).
        EXPECT_NEAR(glm::length(Vec(hit.normal) - brute->normal), 0.0, kTolerance) << "ray " << n;
        EXPECT_EQ(hit.back_face, glm::dot(Vec(d), brute->normal) > 0) << "ray " << n;
    }
    *compared_hits = hits;
}

TEST(Mesh, MatchesBruteForceOnARandomBlock) {
    int hits = 0;
    compareWithBruteForce(randomField(7, 6, 1), 0.5f, false, 4000, 2, &hits);
    // The ray set must exercise the surface and walls, not only misses.
    EXPECT_GT(hits, 1000);
}

TEST(Mesh, MatchesBruteForceOnATiledField) {
    int hits = 0;
    compareWithBruteForce(randomField(5, 4, 3), 0.3f, true, 3000, 4, &hits);
    EXPECT_GT(hits, 1000);
}

TEST(Mesh, TriangleAndWallCounts) {
    const Image field = randomField(7, 6, 5, 0.1f, 1.0f);  // no zero heights: full walls
    const HeightFieldMesh block(field, 0.2f, false);
    EXPECT_EQ(block.surfaceTriangleCount(), size_t(2 * 6 * 5));
    EXPECT_EQ(block.wallTriangleCount(), size_t(2 * (2 * 5 + 2 * 6)));
    const HeightFieldMesh tile(field, 0.2f, true);
    EXPECT_EQ(tile.surfaceTriangleCount(), size_t(2 * 7 * 6));
    EXPECT_EQ(tile.wallTriangleCount(), 0u);
    // A field of zeros has walls of zero height: none are built.
    const HeightFieldMesh floor(Image(4, 4, 1, 0.0f), 0.2f, false);
    EXPECT_EQ(floor.wallTriangleCount(), 0u);
    EXPECT_TRUE(floor.flat());
}

TEST(Mesh, SamplesSitWhereTheGridSays) {
    const Image field = randomField(5, 4, 6);
    const float depth = 0.4f;
    const HeightFieldMesh block(field, depth, false);
    const HeightFieldMesh tile(field, depth, true);
    for (int j = 0; j < 4; ++j) {
        for (int i = 0; i < 5; ++i) {
            // Row 0 of the image is the v = 1 edge (README, "Surface"). 1e-6: v = 1 - j / 3 is not
            // exact in float, and the rounding lands 2e-7 of a cell away from the vertex.
            EXPECT_NEAR(block.surfaceHeight(float(i) / 4.0f, 1.0f - float(j) / 3.0f),
                        field.at(i, j) * depth, 1e-6f);
            EXPECT_NEAR(tile.surfaceHeight(float(i) / 5.0f, j == 0 ? 0.0f : 1.0f - float(j) / 4.0f),
                        field.at(i, j) * depth, 1e-6f);
        }
    }
    // The tile's far edges repeat its near ones.
    for (float v : {0.1f, 0.5f, 0.9f})
        EXPECT_NEAR(tile.surfaceHeight(1.0f, v), tile.surfaceHeight(0.0f, v), 1e-6f);
}

TEST(Mesh, AgreesWithTheReliefMapSurface) {
    // Two implementations of the one triangulation (README, "Surface"): the mesh and core/relief_map.
    for (bool tiled : {false, true}) {
        const Image field = randomField(9, 7, 7);
        const float depth = 0.3f;
        const HeightFieldMesh mesh(field, depth, tiled);
        const ReliefMap relief = buildReliefMap(field, depth, tiled);
        Rng rng(8, 0, 0, 0, 0);
        for (int n = 0; n < 2000; ++n) {
            const float u = rng.uniform(), v = rng.uniform();
            // 1e-6: one float rounding of heights <= 0.3
            EXPECT_NEAR(mesh.surfaceHeight(u, v), relief.heightAt(u, v) * depth, 1e-6f)
                << "tiled " << tiled << " at (" << u << ", " << v << ")";
        }
    }
}

TEST(Mesh, TiledRayWalksManyTiles) {
    // A shallow ray over a tiled field crosses several tiles before it meets the surface;
    // the brute force replicates tiles far enough out to see the same hit.
    const Image field = randomField(4, 4, 9, 0.0f, 1.0f);
    const float depth = 0.05f;
    const HeightFieldMesh mesh(field, depth, true);
    std::vector<Tri> tris;
    for (int a = -1; a <= 12; ++a)
        for (int b = -1; b <= 12; ++b) {
            auto t = bruteTriangles(field, depth, true, a, b);
            tris.insert(tris.end(), t.begin(), t.end());
        }
    Rng rng(10, 0, 0, 0, 0);
    int far_hits = 0;
    for (int n = 0; n < 300; ++n) {
        const glm::vec3 o(rng.uniform(), rng.uniform(), depth * 1.01f);
        const float phi = 0.3f + 1.0f * rng.uniform();  // toward +u, +v
        const float elevation = 0.004f + 0.01f * rng.uniform();
        const glm::vec3 d = glm::normalize(glm::vec3(std::cos(phi), std::sin(phi), -elevation));
        MeshHit hit;
        const bool embree = mesh.intersect(o, d, 0.0f, 1e30f, &hit);
        const auto brute = bruteIntersect(tris, Vec(o), Vec(d));
        if (brute && (brute->ambiguous || brute->position.x > 12 || brute->position.y > 12))
            continue;
        ASSERT_EQ(embree, brute.has_value()) << "ray " << n;
        if (!embree) continue;
        EXPECT_NEAR(hit.t, brute->t, 1e-4) << "ray " << n;  // t up to ~15: float spacing 1e-6
        if (brute->t > 2.0) ++far_hits;
    }
    EXPECT_GT(far_hits, 50);  // the walk really went beyond the first tiles
}

TEST(Mesh, RefusesBadInput) {
    EXPECT_THROW(HeightFieldMesh(Image(1, 5, 1), 0.1f, false), Error);
    EXPECT_THROW(HeightFieldMesh(Image(4, 4, 3), 0.1f, false), Error);
    EXPECT_THROW(HeightFieldMesh(Image(4, 4, 1), -1.0f, false), Error);
}

}  // namespace
}  // namespace btf
