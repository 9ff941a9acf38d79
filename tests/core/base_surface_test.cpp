// Curved base surfaces (core/base_surface.h): orthonormal, finite frames everywhere (the
// sphere's poles and the seams included), tangents and scaling factors against finite
// differences of the position, the tessellation's normals, orientation and texture-space
// cover, the height scale against the mesh area, and one-line errors naming the key.
#include "core/base_surface.h"

#include "core/error.h"
#include "core/math.h"
#include "test_util.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace btf {
namespace {

using nlohmann::json;

BaseSurface torus(json params = json::object()) {
    return BaseSurface::make(BaseShape::Torus, params, true);
}
BaseSurface sphere(json params = json::object()) {
    return BaseSurface::make(BaseShape::Sphere, params, true);
}

void expectRefused(BaseShape shape, const json& params, bool tiled,
                   const std::vector<std::string>& parts) {
    const std::string message = test::errorOf([&] { BaseSurface::make(shape, params, tiled); });
    ASSERT_FALSE(message.empty()) << "accepted: " << params.dump();
    EXPECT_EQ(message.find('\n'), std::string::npos) << "not one line: " << message;
    for (const auto& part : parts)
        EXPECT_NE(message.find(part), std::string::npos) << "'" << part << "' not in: " << message;
}

bool finite(const glm::vec3& v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

// Texture coordinates that matter: a grid over the whole range, the seams and poles exactly,
// points just inside them, and coordinates outside the range (periodic / clamped).
std::vector<glm::vec2> probeCoordinates(const BaseSurface& s) {
    const glm::vec2 r = s.repeat();
    std::vector<float> us, vs;
    for (int k = 0; k <= 16; ++k) {
        us.push_back(r.x * float(k) / 16.0f);
        vs.push_back(r.y * float(k) / 16.0f);
    }
    for (float e : {1e-6f, 1e-3f}) {
        us.insert(us.end(), {e, r.x - e});
        vs.insert(vs.end(), {e, r.y - e});
    }
    us.insert(us.end(), {-0.3f, r.x + 0.7f, 3.0f * r.x, 1e30f, -1e30f});
    vs.insert(vs.end(), {-0.3f, r.y + 0.7f});
    std::vector<glm::vec2> out;
    for (float u : us)
        for (float v : vs) out.push_back({u, v});
    return out;
}

void expectOrthonormalFrames(const BaseSurface& s) {
    // Frames are computed in double and rounded to float: a few float ulps of error.
    constexpr float kTol = 1e-5f;
    for (const glm::vec2& uv : probeCoordinates(s)) {
        const BaseFrame f = s.frame(uv);
        SCOPED_TRACE("uv = (" + std::to_string(uv.x) + ", " + std::to_string(uv.y) + ")");
        ASSERT_TRUE(finite(f.position) && finite(f.normal) && finite(f.tangent) &&
                    finite(f.bitangent));
        ASSERT_TRUE(std::isfinite(f.scale.x) && std::isfinite(f.scale.y));
        EXPECT_NEAR(glm::length(f.normal), 1.0f, kTol);
        EXPECT_NEAR(glm::length(f.tangent), 1.0f, kTol);
        EXPECT_NEAR(glm::length(f.bitangent), 1.0f, kTol);
        EXPECT_NEAR(glm::dot(f.normal, f.tangent), 0.0f, kTol);
        EXPECT_NEAR(glm::dot(f.normal, f.bitangent), 0.0f, kTol);
        EXPECT_NEAR(glm::dot(f.tangent, f.bitangent), 0.0f, kTol);
        // bitangent = normal x tangent, so (tangent, bitangent, normal) is right-handed.
        EXPECT_LT(glm::length(glm::cross(f.normal, f.tangent) - f.bitangent), kTol);
        EXPECT_GE(f.scale.x, 0.0f);
        EXPECT_GT(f.scale.y, 0.0f);
    }
}

TEST(BaseSurface, FramesAreOrthonormalAndFiniteEverywhere) {
    {
        SCOPED_TRACE("torus");
        expectOrthonormalFrames(torus());
        expectOrthonormalFrames(torus({{"major_radius", 3.0}, {"minor_radius", 2.9}}));
    }
    {
        SCOPED_TRACE("sphere");
        expectOrthonormalFrames(sphere());
        expectOrthonormalFrames(sphere({{"radius", 0.01}, {"repeat", {1, 1}}}));
    }
    {
        SCOPED_TRACE("plane");
        expectOrthonormalFrames(BaseSurface::make(BaseShape::Plane, json::object(), false));
    }
    // A non-finite coordinate gives a finite frame (no NaN leaves the base).
    const BaseFrame f = torus().frame({std::numeric_limits<float>::quiet_NaN(), INFINITY});
    EXPECT_TRUE(finite(f.position) && finite(f.normal) && finite(f.tangent));
}

// dP/du and dP/dv by central differences in double around (u, v) (the frame's float
// positions would put rounding noise of ~1e-7 / eps into the quotient).
void expectMatchesFiniteDifferences(const BaseSurface& s, glm::vec2 uv) {
    SCOPED_TRACE("uv = (" + std::to_string(uv.x) + ", " + std::to_string(uv.y) + ")");
    constexpr float kEps = 1e-3f;
    const BaseFrame f = s.frame(uv);
    const glm::vec3 du =
        (s.frame(uv + glm::vec2(kEps, 0)).position - s.frame(uv - glm::vec2(kEps, 0)).position) /
        (2.0f * kEps);
    const glm::vec3 dv =
        (s.frame(uv + glm::vec2(0, kEps)).position - s.frame(uv - glm::vec2(0, kEps)).position) /
        (2.0f * kEps);
    // Central differences: truncation ~ eps^2 * curvature terms (~1e-6 here) plus float
    // rounding of positions of size ~1.4 divided by 2 eps (~1e-4): 1e-3 relative covers both.
    constexpr float kTol = 1e-3f;
    EXPECT_NEAR(glm::length(du), f.scale.x, kTol * std::max(1.0f, f.scale.x));
    EXPECT_NEAR(glm::length(dv), f.scale.y, kTol * std::max(1.0f, f.scale.y));
    EXPECT_LT(glm::length(glm::normalize(du) - f.tangent), kTol);
    EXPECT_LT(glm::length(glm::normalize(dv) - f.bitangent), kTol);
    // The normal is the outward normal of the parametrized surface.
    EXPECT_LT(glm::length(glm::normalize(glm::cross(du, dv)) - f.normal), kTol);
    // Curvatures: dN/du = k.x dP/du, dN/dv = k.y dP/dv (same error budget as above).
    const glm::vec3 ndu =
        (s.frame(uv + glm::vec2(kEps, 0)).normal - s.frame(uv - glm::vec2(kEps, 0)).normal) /
        (2.0f * kEps);
    const glm::vec3 ndv =
        (s.frame(uv + glm::vec2(0, kEps)).normal - s.frame(uv - glm::vec2(0, kEps)).normal) /
        (2.0f * kEps);
    const glm::vec2 k = s.curvature(uv);
    EXPECT_LT(glm::length(ndu - k.x * du), kTol * std::max(1.0f, glm::length(ndu)));
    EXPECT_LT(glm::length(ndv - k.y * dv), kTol * std::max(1.0f, glm::length(ndv)));
}

TEST(BaseSurface, TangentsAndScalesAreThePositionsDerivatives) {
    const BaseSurface t = torus({{"major_radius", 1.5}, {"minor_radius", 0.5}, {"repeat", {5, 2}}});
    const BaseSurface s = sphere({{"radius", 2.0}, {"repeat", {6, 3}}});
    for (const BaseSurface* base : {&t, &s}) {
        const glm::vec2 r = base->repeat();
        for (int i = 0; i < 7; ++i) {
            for (int j = 0; j < 7; ++j) {
                // Sphere: stay 0.01 away from the poles, where dP/du vanishes and the
                // difference quotient in v would straddle the clamp.
                const glm::vec2 uv(r.x * (float(i) + 0.3f) / 7.0f,
                                   0.01f + (r.y - 0.02f) * float(j) / 6.0f);
                expectMatchesFiniteDifferences(*base, uv);
            }
        }
        // The seam u = 0 as well.
        expectMatchesFiniteDifferences(*base, {0.0f, 0.5f * r.y});
    }
    // Torus: the v seam too; the outer equator is at v = 0: normal +x at u = 0.
    expectMatchesFiniteDifferences(t, {0.4f, 0.0f});
    const BaseFrame outer = t.frame({0.0f, 0.0f});
    EXPECT_NEAR(outer.position.x, 2.0f, 1e-6f);  // R + r
    EXPECT_NEAR(outer.normal.x, 1.0f, 1e-6f);
}

TEST(BaseSurface, ShapesMatchTheirEquations) {
    const BaseSurface t = torus({{"major_radius", 1.2}, {"minor_radius", 0.3}, {"repeat", {7, 3}}});
    const BaseSurface s = sphere({{"radius", 0.8}, {"repeat", {8, 4}}});
    for (int i = 0; i < 13; ++i) {
        for (int j = 0; j < 11; ++j) {
            const glm::vec2 uvt(7.0f * float(i) / 13.0f, 3.0f * float(j) / 10.0f);
            const BaseFrame ft = t.frame(uvt);
            // Distance from the tube's centre circle is r; the normal points away from it.
            const glm::vec3 p = ft.position;
            const float ring = std::hypot(p.x, p.y);
            const glm::vec3 centre = glm::vec3(p.x, p.y, 0.0f) * (1.2f / ring);
            EXPECT_NEAR(glm::length(p - centre), 0.3f, 1e-5f);
            EXPECT_LT(glm::length(glm::normalize(p - centre) - ft.normal), 1e-5f);
            // Periodic in u and v.
            EXPECT_LT(glm::length(t.frame(uvt + glm::vec2(7.0f, -3.0f)).position - p), 1e-5f);

            const glm::vec2 uvs(8.0f * float(i) / 13.0f, 4.0f * float(j) / 10.0f);
            const BaseFrame fs = s.frame(uvs);
            EXPECT_NEAR(glm::length(fs.position), 0.8f, 1e-6f);
            EXPECT_LT(glm::length(fs.position / 0.8f - fs.normal), 1e-5f);
            // v runs from the south pole to the north pole.
            EXPECT_NEAR(fs.position.z, -0.8f * std::cos(kPi * uvs.y / 4.0f), 1e-5f);
        }
    }
    // The poles: the limit frame, scale.x exactly 0, continuous with the frames beside it.
    for (float v : {0.0f, 4.0f}) {
        const BaseFrame pole = s.frame({1.3f, v});
        const BaseFrame near = s.frame({1.3f, v == 0.0f ? 1e-4f : 4.0f - 1e-4f});
        EXPECT_EQ(pole.scale.x, 0.0f);
        EXPECT_NEAR(std::abs(pole.normal.z), 1.0f, 1e-7f);
        EXPECT_LT(glm::length(pole.tangent - near.tangent), 1e-3f);
        EXPECT_LT(glm::length(pole.bitangent - near.bitangent), 1e-3f);
    }
    // Beyond a pole v is clamped (the frame does not turn over).
    EXPECT_EQ(s.frame({1.3f, -0.5f}).position, s.frame({1.3f, 0.0f}).position);
}

// Sum of triangle areas of the mesh, in world space and in texture space (signed, so a
// triangle wound the wrong way in (u, v) subtracts).
void meshAreas(const BaseMesh& m, double* world, double* texture) {
    *world = *texture = 0.0;
    for (size_t k = 0; k < m.indices.size(); k += 3) {
        const uint32_t a = m.indices[k], b = m.indices[k + 1], c = m.indices[k + 2];
        *world += 0.5 * glm::length(glm::dvec3(glm::cross(m.positions[b] - m.positions[a],
                                                          m.positions[c] - m.positions[a])));
        const glm::dvec2 e1 = glm::dvec2(m.uvs[b] - m.uvs[a]), e2 = glm::dvec2(m.uvs[c] - m.uvs[a]);
        *texture += 0.5 * (e1.x * e2.y - e1.y * e2.x);
    }
}

TEST(BaseSurface, MeshNormalsUvsAndOrientationAreConsistent) {
    for (const BaseSurface& s : {torus(), sphere()}) {
        SCOPED_TRACE(s.shape() == BaseShape::Torus ? "torus" : "sphere");
        const int su = 48, sv = 24;
        const BaseMesh m = s.tessellate(su, sv);
        const size_t vertices = size_t(su + 1) * size_t(sv + 1);
        ASSERT_EQ(m.positions.size(), vertices);
        ASSERT_EQ(m.normals.size(), vertices);
        ASSERT_EQ(m.tangents.size(), vertices);
        ASSERT_EQ(m.uvs.size(), vertices);
        ASSERT_EQ(m.indices.size(), size_t(su) * size_t(sv) * 6);
        for (size_t k = 0; k < vertices; ++k) {
            const BaseFrame f = s.frame(m.uvs[k]);
            // The seam vertices take the frame at 0: the same point up to float rounding.
            EXPECT_LT(glm::length(m.positions[k] - f.position), 1e-5f);
            EXPECT_LT(glm::length(m.normals[k] - f.normal), 1e-5f);
            EXPECT_LT(glm::length(m.tangents[k] - f.tangent), 1e-5f);
            EXPECT_NEAR(glm::dot(m.normals[k], m.tangents[k]), 0.0f, 1e-5f);
        }
        // uvs span the whole texture range; seams are watertight (identical positions).
        EXPECT_EQ(m.uvs.front(), glm::vec2(0.0f));
        EXPECT_EQ(m.uvs.back(), s.repeat());
        for (int j = 0; j <= sv; ++j)
            EXPECT_EQ(m.positions[size_t(j) * (su + 1)], m.positions[size_t(j) * (su + 1) + su]);
        // Counter-clockwise from outside: each non-degenerate triangle's geometric normal
        // agrees with its vertex normals.
        for (size_t k = 0; k < m.indices.size(); k += 3) {
            const glm::vec3 a = m.positions[m.indices[k]], b = m.positions[m.indices[k + 1]],
                            c = m.positions[m.indices[k + 2]];
            const glm::vec3 n = glm::cross(b - a, c - a);
            if (glm::length(n) < 1e-9f) continue;  // a sphere pole triangle (zero area)
            for (int corner = 0; corner < 3; ++corner)
                EXPECT_GT(glm::dot(n, m.normals[m.indices[k + corner]]), 0.0f);
        }
        // Texture space: the triangles tile the rectangle once, all wound the same way.
        double world = 0.0, texture = 0.0;
        meshAreas(m, &world, &texture);
        EXPECT_NEAR(texture, double(s.repeat().x * s.repeat().y), 1e-4);
    }
    EXPECT_NE(test::errorOf([] { torus().tessellate(0, 4); }).find("segments"), std::string::npos);
}

TEST(BaseSurface, HeightScaleIsTheMeanTileSideAndBoundsHold) {
    for (const BaseSurface& s : {torus({{"repeat", {6, 2}}}), sphere({{"radius", 1.5}})}) {
        SCOPED_TRACE(s.shape() == BaseShape::Torus ? "torus" : "sphere");
        // A fine mesh's area is the surface's to O(1 / segments^2) (~1e-4 relative at 512 x
        // 256 segments; the chords cut corners): 1e-3 relative.
        double world = 0.0, texture = 0.0;
        meshAreas(s.tessellate(512, 256), &world, &texture);
        const double tiles = double(s.repeat().x) * double(s.repeat().y);
        EXPECT_NEAR(double(s.heightScale()) * s.heightScale() * tiles, world, 1e-3 * world);

        // displaced = position + heightScale * h * normal, inside boundingRadius.
        const float max_h = 0.2f;
        const float bound = s.boundingRadius(max_h);
        for (const glm::vec2& uv : probeCoordinates(s)) {
            const BaseFrame f = s.frame(uv);
            const glm::vec3 d = s.displaced(uv, max_h);
            EXPECT_LT(glm::length(d - (f.position + s.heightScale() * max_h * f.normal)), 1e-6f);
            EXPECT_LE(glm::length(d - s.center()), bound * (1.0f + 1e-6f));
        }
    }
    // A sphere displaced by a constant h is the sphere of radius R + heightScale * h.
    const BaseSurface s = sphere();
    EXPECT_NEAR(glm::length(s.displaced({2.2f, 1.7f}, 0.1f)), 1.0f + 0.1f * s.heightScale(), 1e-6f);
    EXPECT_FLOAT_EQ(s.boundingRadius(0.1f), 1.0f + 0.1f * s.heightScale());
}

TEST(BaseSurface, ParametersHaveDefaultsAndBadOnesNameTheKey) {
    const BaseSurface t = torus();
    EXPECT_EQ(t.majorRadius(), 1.0f);
    EXPECT_EQ(t.minorRadius(), 0.4f);
    EXPECT_EQ(t.repeat(), glm::vec2(8, 3));
    EXPECT_EQ(t.params(), json({{"major_radius", 1.0}, {"minor_radius", 0.4}, {"repeat", {8, 3}}}));
    const BaseSurface s = sphere();
    EXPECT_EQ(s.majorRadius(), 1.0f);
    EXPECT_EQ(s.repeat(), glm::vec2(8, 4));
    EXPECT_EQ(s.params(), json({{"radius", 1.0}, {"repeat", {8, 4}}}));
    EXPECT_EQ(BaseSurface::make(BaseShape::Plane, json::object(), false).heightScale(), 1.0f);

    const BaseShape T = BaseShape::Torus, S = BaseShape::Sphere;
    expectRefused(T, {{"minor_radius", 1.5}}, true,
                  {"base.params.minor_radius", "smaller than major_radius"});
    expectRefused(T, {{"major_radius", -1}}, true, {"base.params.major_radius", "> 0"});
    expectRefused(T, {{"minor_radius", "thin"}}, true, {"base.params.minor_radius", "number"});
    expectRefused(T, {{"repeat", {0, 3}}}, true, {"base.params.repeat", "whole numbers"});
    expectRefused(T, {{"repeat", {2.5, 3}}}, true, {"base.params.repeat", "[2.5,3]"});
    expectRefused(T, {{"repeat", {8}}}, true, {"base.params.repeat"});
    expectRefused(T, {{"radius", 1}}, true,
                  {"base.params.radius", "unknown key for a torus", "minor_radius"});
    expectRefused(S, {{"minor_radius", 1}}, true, {"base.params.minor_radius", "sphere", "radius"});
    expectRefused(S, {{"radius", 0}}, true, {"base.params.radius", "> 0"});
    expectRefused(BaseShape::Plane, {{"radius", 1}}, false,
                  {"base.params.radius", "takes no parameters"});
    expectRefused(T, json::object(), false, {"tiled", "torus", "true"});
    expectRefused(S, json::object(), false, {"tiled", "sphere"});
    expectRefused(T, json::array(), true, {"base.params", "object"});
}

TEST(BaseSurface, SceneFilesValidateTheirBase) {
    const json untiled = {{"version", 1}, {"base", {{"shape", "sphere"}}}};
    const std::string message = test::errorOf([&] { sceneFromJson(untiled, {}); });
    EXPECT_NE(message.find("tiled"), std::string::npos) << message;

    json tiled = untiled;
    tiled["tiled"] = true;
    tiled["base"]["params"] = {{"radius", 2}};
    const Scene scene = sceneFromJson(tiled, {});
    EXPECT_EQ(scene.json["base"]["params"], json({{"radius", 2.0}, {"repeat", {8, 4}}}));
    const BaseSurface s = BaseSurface::fromScene(scene);
    EXPECT_EQ(s.shape(), BaseShape::Sphere);
    EXPECT_EQ(s.majorRadius(), 2.0f);
    // The effective JSON loads back to the same base.
    EXPECT_EQ(sceneFromJson(scene.json, {}).base_params, scene.base_params);
}

}  // namespace
}  // namespace btf
