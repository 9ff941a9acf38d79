// Embree ground truth for curved bases (synth/curved_trace.h): a sphere displaced by a
// constant height renders the disc of the larger sphere (analytic silhouette) with analytic
// Lambert shading, grazing views and lights stay finite, and object-scale shadows only ever
// darken.
#include "synth/curved_trace.h"

#include "core/error.h"
#include "core/math.h"

#include <gtest/gtest.h>
#include <glm/gtc/matrix_transform.hpp>

#include <cmath>

namespace btf {
namespace {

using nlohmann::json;

json sphereScene(double albedo, double ambient) {
    return {{"version", 1},
            {"tiled", true},
            {"height", {{"generator", "plane"}, {"size", 32}, {"level", 1.0}}},
            {"depth", 0.1},
            {"ambient", {{"value", {ambient, ambient, ambient}}}},
            {"diffuse", {{"model", "lambert"}, {"map", {{"value", {albedo, albedo, albedo, 0}}}}}},
            {"base", {{"shape", "sphere"}, {"params", {{"radius", 1.0}, {"repeat", {4, 2}}}}}}};
}

json stonesTorus() {
    return {
        {"version", 1},
        {"tiled", true},
        {"height", {{"generator", "stones"}, {"size", 32}, {"stones", 3}, {"seed", 3}}},
        {"depth", 0.15},
        {"diffuse", {{"model", "oren-nayar"}, {"map", {{"generator", "stones-albedo"}}}}},
        {"specular", {{"model", "cook-torrance"}, {"map", {{"value", {0.04, 0.04, 0.04, 0.2}}}}}},
        {"base",
         {{"shape", "torus"},
          {"params", {{"major_radius", 1.0}, {"minor_radius", 0.4}, {"repeat", {4, 2}}}}}}};
}

CurvedCamera lookAt(const glm::vec3& eye, const glm::vec3& target, int size, float fovy_degrees) {
    CurvedCamera c;
    c.eye = eye;
    c.width = c.height = size;
    const glm::mat4 view = glm::lookAt(eye, target, glm::vec3(0, 0, 1));
    const glm::mat4 proj = glm::perspective(radians(fovy_degrees), 1.0f, 0.01f, 100.0f);
    c.inv_view_proj = glm::mat4(glm::inverse(glm::dmat4(proj * view)));
    return c;
}

// The ray of pixel (column, row)'s centre, as CurvedTracer::render makes it (in double).
void pixelRay(const CurvedCamera& c, int column, int row, glm::dvec3* origin, glm::dvec3* dir) {
    const glm::dmat4 inverse(c.inv_view_proj);
    const double x = 2.0 * (column + 0.5) / c.width - 1.0, y = 1.0 - 2.0 * (row + 0.5) / c.height;
    const glm::dvec4 n = inverse * glm::dvec4(x, y, -1, 1), f = inverse * glm::dvec4(x, y, 1, 1);
    *origin = glm::dvec3(n) / n.w;
    *dir = glm::normalize(glm::dvec3(f) / f.w - *origin);
}

bool finite(const Image& image) {
    for (float x : image.data)
        if (!std::isfinite(x)) return false;
    return true;
}

TEST(CurvedTrace, ConstantHeightSphereRendersTheDiscOfTheLargerSphere) {
    const Scene scene = sceneFromJson(sphereScene(0.6, 0.0), {});
    const CurvedTracer tracer(scene);
    const float radius = 1.0f + tracer.base().heightScale() * 0.1f;  // R + k depth
    // The mesh's vertices lie on that sphere and its flat triangles inside it by at most the
    // sagitta of half a cell diagonal: cells span 2 pi / 128 in u and pi / 64 in v (0.049
    // rad), half the diagonal 0.035 rad, sagitta 1 - cos(0.035) = 6e-4 of the radius.
    constexpr double kSagitta = 1e-3;

    // A ray along -x meets the equator vertex at u = 0 (column 0, row 32 = H repeat.y / 2).
    const auto hit = tracer.intersect({5, 0, 0}, {-1, 0, 0}, 0.0f, 100.0f);
    ASSERT_TRUE(hit);
    EXPECT_NEAR(hit->t, 5.0f - radius, 1e-5f);  // float rounding of coordinates ~5
    EXPECT_NEAR(hit->ns.x, 1.0f, 1e-6f);
    EXPECT_NEAR(hit->uv.x, 0.0f, 1e-6f);
    EXPECT_NEAR(hit->uv.y, 1.0f, 1e-6f);
    EXPECT_NEAR(hit->h, 0.1f, 1e-7f);

    const CurvedCamera camera = lookAt({3.2f, -1.6f, 1.1f}, {0, 0, 0}, 81, 40.0f);
    const Image image = tracer.render(camera, {0, 0, 1});
    ASSERT_TRUE(finite(image));
    int inside = 0, in_band = 0;
    for (int row = 0; row < camera.height; ++row) {
        for (int column = 0; column < camera.width; ++column) {
            glm::dvec3 o, d;
            pixelRay(camera, column, row, &o, &d);
            // Distance of the ray's line from the centre.
            const double miss = glm::length(glm::cross(o, d)) / radius;
            const float coverage = image.at(column, row, 3);
            if (miss < 1.0 - kSagitta) {
                EXPECT_EQ(coverage, 1.0f) << column << ", " << row;
                ++inside;
            } else if (miss > 1.0 + 1e-6) {  // float rounding of the vertices
                EXPECT_EQ(coverage, 0.0f) << column << ", " << row;
            } else {
                ++in_band;
            }
        }
    }
    EXPECT_GT(inside, 1000);  // the disc is ~40 pixels across
    EXPECT_LT(in_band, 40);   // the band is a fraction of a pixel wide: about one ring
}

TEST(CurvedTrace, FlatLitLambertSphereHasTheAnalyticRadiance) {
    const double albedo = 0.6, ambient = 0.03;
    const Scene scene = sceneFromJson(sphereScene(albedo, ambient), {});
    const CurvedTracer tracer(scene);
    const double radius = 1.0 + tracer.base().heightScale() * 0.1;
    // About 90 degrees from the view: half the disc lit, half behind the terminator.
    const glm::dvec3 light = glm::normalize(glm::dvec3(0.3, 0.9, 0.3));
    const CurvedCamera camera = lookAt({3.2f, -1.6f, 1.1f}, {0, 0, 0}, 65, 40.0f);
    const Image volume = tracer.render(camera, glm::vec3(light));
    CurvedTraceOptions object_options;
    object_options.shadow_reach = ShadowReach::Object;
    const Image object = tracer.render(camera, glm::vec3(light), object_options);
    int lit = 0, unlit = 0;
    for (int row = 0; row < camera.height; ++row) {
        for (int column = 0; column < camera.width; ++column) {
            // A convex surface shadows nothing but its own back: both reaches agree.
            for (int c = 0; c < 4; ++c)
                EXPECT_EQ(volume.at(column, row, c), object.at(column, row, c));
            if (volume.at(column, row, 3) != 1.0f) continue;
            glm::dvec3 o, d;
            pixelRay(camera, column, row, &o, &d);
            // Nearer root of |o + t d| = radius.
            const double b = glm::dot(o, d), c = glm::dot(o, o) - radius * radius;
            const double disc = b * b - c;
            ASSERT_GE(disc, 0.0);
            const glm::dvec3 n = (o + (-b - std::sqrt(disc)) * d) / radius;
            if (glm::dot(n, -d) < 0.3) continue;  // near the silhouette the facets show
            const double cos_l = glm::dot(n, light);
            const float value = volume.at(column, row, 0);
            // Within 0.05 of the terminator a facet's plane (off the sphere's normal by up to
            // half a cell diagonal, 0.035 rad) may already face away from the light.
            if (cos_l > 0.05) {
                // The mesh's hit lies up to the sagitta (6e-4 radius) from the sphere's, and
                // its blended normal is off by the chord's angle squared: together ~2e-3 rad
                // at n.v >= 0.3, times rho / pi = 0.19 per rad: 4e-4; 2e-3 leaves 5x.
                EXPECT_NEAR(value, ambient + albedo * kInvPi * cos_l, 2e-3)
                    << column << ", " << row;
                ++lit;
            } else if (cos_l < -0.05) {
                // Behind the terminator: ambient only (float rounding of 0.03).
                EXPECT_NEAR(value, ambient, 1e-7) << column << ", " << row;
                ++unlit;
            }
        }
    }
    EXPECT_GT(lit, 300);
    EXPECT_GT(unlit, 100);
}

TEST(CurvedTrace, GrazingViewsAndLightsStayFiniteAndObjectShadowsOnlyDarken) {
    const Scene scene = sceneFromJson(stonesTorus(), {});
    const CurvedTracer tracer(scene);
    EXPECT_EQ(tracer.vertexCount(), size_t(32 * 4) * size_t(32 * 2));
    EXPECT_EQ(tracer.triangleCount(), 2 * tracer.vertexCount());  // closed: wraps both ways
    // An eye in the torus's plane: the whole outline is grazing, and the inner equator too.
    const CurvedCamera side = lookAt({0.0f, -3.0f, 0.02f}, {0, 0, 0}, 48, 45.0f);
    for (const glm::vec3& light : {glm::vec3(0, 0, 1), glm::vec3(1, 0, 0), glm::vec3(0, 1, 1e-4f),
                                   glm::vec3(0, 0, -1), glm::vec3(0, -1, 0)}) {
        for (ShadowReach reach : {ShadowReach::Volume, ShadowReach::Object}) {
            CurvedTraceOptions options;
            options.shadow_reach = reach;
            options.samples_per_axis = 2;
            const Image image = tracer.render(side, light, options);
            ASSERT_TRUE(finite(image));
            float covered = 0.0f;
            for (size_t p = 0; p < image.texelCount(); ++p) {
                const float* texel = &image.data[p * 4];
                EXPECT_GE(std::min({texel[0], texel[1], texel[2]}), 0.0f);
                EXPECT_GE(texel[3], 0.0f);
                EXPECT_LE(texel[3], 1.0f);
                covered += texel[3];
            }
            EXPECT_GT(covered, 100.0f);
        }
    }

    // Looking at the inner wall of the far side of the hole with the light low from +x: the
    // near side of the tube shadows it (object scale), which only ShadowReach::Object sees.
    const CurvedCamera inner = lookAt({1.2f, 0.0f, 1.6f}, {-0.6f, 0.0f, 0.0f}, 48, 40.0f);
    const glm::vec3 low = glm::normalize(glm::vec3(1.0f, 0.0f, 0.15f));
    const Image volume = tracer.render(inner, low);
    CurvedTraceOptions object_options;
    object_options.shadow_reach = ShadowReach::Object;
    const Image object = tracer.render(inner, low, object_options);
    int darker = 0;
    for (size_t p = 0; p < volume.texelCount(); ++p) {
        EXPECT_EQ(volume.data[p * 4 + 3], object.data[p * 4 + 3]);  // same hits
        for (int c = 0; c < 3; ++c) EXPECT_LE(object.data[p * 4 + c], volume.data[p * 4 + c]);
        if (object.data[p * 4] < volume.data[p * 4]) ++darker;
    }
    EXPECT_GT(darker, 50);
}

TEST(CurvedTrace, RefusesAFlatBaseAndBadArguments) {
    json flat = sphereScene(0.5, 0.0);
    flat.erase("base");
    try {
        CurvedTracer tracer(sceneFromJson(flat, {}));
        FAIL() << "accepted a plane";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("plane"), std::string::npos) << e.what();
    }
    const CurvedTracer tracer(sceneFromJson(sphereScene(0.5, 0.0), {}));
    const CurvedCamera camera = lookAt({3, 0, 0}, {0, 0, 0}, 8, 40.0f);
    EXPECT_THROW(tracer.render(camera, glm::vec3(0.0f)), Error);
    CurvedTraceOptions options;
    options.samples_per_axis = 0;
    EXPECT_THROW(tracer.render(camera, {0, 0, 1}, options), Error);
}

}  // namespace
}  // namespace btf
