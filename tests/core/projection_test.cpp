// The rectifying projection (core/projection.h) against its definition and the thesis's
// eq. 3.9 matrix.
#include "core/projection.h"

#include "core/directions.h"
#include "core/error.h"
#include "core/math.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

namespace btf {
namespace {

const std::vector<float> kDepths{0.0f, 0.05f, 0.15f, 0.5f, 1.0f};

std::array<glm::vec3, 8> corners(float depth) {
    std::array<glm::vec3, 8> c;
    for (int i = 0; i < 8; ++i)
        c[size_t(i)] = {float(i & 1), float((i >> 1) & 1), (i >> 2) ? depth : 0.0f};
    return c;
}

// Views: the 81 of the set, a phi sweep over all quadrants at several theta, and grazing.
std::vector<Direction> views() {
    std::vector<Direction> v(directions().begin(), directions().end());
    for (float theta_deg : {5.0f, 30.0f, 60.0f, 80.0f, 89.0f, 89.9f}) {
        for (int j = -8; j <= 40; ++j)
            v.push_back({radians(theta_deg), radians(float(j) * 10.0f + 3.0f)});
    }
    for (float phi_deg : {0.0f, 90.0f, 180.0f, 270.0f, 360.0f})
        v.push_back({radians(89.9f), radians(phi_deg)});
    return v;
}

// Row vector (u, v, z, 1) times the 4 x 4 matrix.
glm::vec4 rowTimes(const glm::vec4& p, const std::array<std::array<float, 4>, 4>& m) {
    glm::vec4 r(0.0f);
    for (int col = 0; col < 4; ++col) {
        for (int row = 0; row < 4; ++row) r[col] += p[row] * m[size_t(row)][size_t(col)];
    }
    return r;
}

TEST(Projection, CornersFillTheUnitSquare) {
    for (const Direction& d : views()) {
        for (float depth : kDepths) {
            const RectifyingProjection p = rectifyingProjection(d.theta, d.phi, depth);
            glm::vec2 lo(1e30f), hi(-1e30f);
            for (const glm::vec3& c : corners(depth)) {
                const glm::vec2 xy = p.apply(c);
                ASSERT_TRUE(std::isfinite(xy.x) && std::isfinite(xy.y));
                lo = glm::min(lo, xy);
                hi = glm::max(hi, xy);
            }
            // 1e-5: float rounding of sx * (u - tx h) + ox with |tx h| up to ~600 (grazing)
            // against a scale of 1 / (1 + |tx| depth) brings errors to a few 1e-6.
            EXPECT_NEAR(lo.x, 0.0f, 1e-5f) << d.theta << " " << d.phi << " " << depth;
            EXPECT_NEAR(lo.y, 0.0f, 1e-5f) << d.theta << " " << d.phi << " " << depth;
            EXPECT_NEAR(hi.x, 1.0f, 1e-5f) << d.theta << " " << d.phi << " " << depth;
            EXPECT_NEAR(hi.y, 1.0f, 1e-5f) << d.theta << " " << d.phi << " " << depth;
        }
    }
}

TEST(Projection, ThetaZeroIsIdentityOnTheTopFace) {
    for (float phi : {0.0f, 1.0f, 2.5f, 4.0f, 6.0f}) {
        for (float depth : kDepths) {
            const RectifyingProjection p = rectifyingProjection(0.0f, phi, depth);
            for (float u = 0.0f; u <= 1.0f; u += 0.125f) {
                for (float v = 0.0f; v <= 1.0f; v += 0.125f) {
                    const glm::vec2 xy = p.apply({u, v, depth});
                    EXPECT_NEAR(xy.x, u, 1e-6f);  // float rounding only: no shear at theta 0
                    EXPECT_NEAR(xy.y, v, 1e-6f);
                }
            }
        }
    }
}

TEST(Projection, ImageAxesFollowUAndV) {
    for (const Direction& d : views()) {
        const RectifyingProjection p = rectifyingProjection(d.theta, d.phi, 0.15f);
        EXPECT_GT(p.sx, 0.0f);
        EXPECT_GT(p.sy, 0.0f);
        for (float h : {0.0f, 0.075f, 0.15f}) {
            for (float t = 0.0f; t < 1.0f; t += 0.1f) {
                const glm::vec2 a = p.apply({t, 0.3f, h}), b = p.apply({t + 0.1f, 0.3f, h});
                EXPECT_GT(b.x, a.x);
                EXPECT_EQ(b.y, a.y);  // u does not move y at all
                const glm::vec2 c = p.apply({0.3f, t, h}), e = p.apply({0.3f, t + 0.1f, h});
                EXPECT_GT(e.y, c.y);
                EXPECT_EQ(e.x, c.x);
            }
        }
    }
}

TEST(Projection, PointsOnOneViewRayShareAnImagePoint) {
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> uni(0.0f, 1.0f);
    for (const Direction& d : views()) {
        const float depth = 0.15f;
        const RectifyingProjection p = rectifyingProjection(d.theta, d.phi, depth);
        if (d.theta > radians(89.5f)) continue;  // the tan clamp bends grazing rays (tested below)
        const glm::vec3 w = d.vector();          // towards the viewer, in (u, v, h) units
        for (int i = 0; i < 20; ++i) {
            const glm::vec3 point(uni(rng), uni(rng), uni(rng) * depth);
            const glm::vec2 xy = p.apply(point);
            for (float t : {-0.1f, 0.05f, 0.1f}) {
                const glm::vec2 moved = p.apply(point + t * w);
                // 1e-5: float rounding of u - tx h with tan(theta) up to 57 (89 degrees).
                EXPECT_NEAR(moved.x, xy.x, 1e-5f) << d.theta << " " << d.phi;
                EXPECT_NEAR(moved.y, xy.y, 1e-5f) << d.theta << " " << d.phi;
            }
            // Off the ray, sideways: the image point moves (the kernel is the ray only).
            const glm::vec3 side =
                glm::normalize(glm::cross(w, glm::vec3(0, 0, 1)) + glm::vec3(1e-3f, 0, 0));
            EXPECT_GT(glm::length(p.apply(point + 0.05f * side) - xy), 1e-4f);
        }
    }
}

TEST(Projection, EqualsThesisEq39ForFirstQuadrant) {
    // Coordinate mapping: the thesis's z is the height fraction h / depth (z = 1 on top) and
    // its (x, y) has (0, 0) at the lower left, as ours (y = 1 is image row 0, the top).
    std::vector<Direction> first_quadrant;
    for (const Direction& d : directions()) {
        if (d.phi <= 0.5f * kPi + 1e-6f) first_quadrant.push_back(d);
    }
    for (float theta_deg : {0.0f, 10.0f, 45.0f, 70.0f, 85.0f, 89.9f}) {
        for (int j = 0; j <= 18; ++j)
            first_quadrant.push_back({radians(theta_deg), radians(5.0f * float(j))});
    }
    std::mt19937 rng(9);
    std::uniform_real_distribution<float> uni(0.0f, 1.0f);
    for (const Direction& d : first_quadrant) {
        for (float depth : {0.05f, 0.15f, 1.0f}) {
            const RectifyingProjection p = rectifyingProjection(d.theta, d.phi, depth);
            const auto m = thesisProjectionMatrix(d.theta, d.phi, depth);
            for (int i = 0; i < 16; ++i) {
                const glm::vec3 point(uni(rng), uni(rng), uni(rng) * depth);
                const glm::vec4 thesis = rowTimes({point.x, point.y, point.z / depth, 1.0f}, m);
                const glm::vec2 ours = p.apply(point);
                // 1e-5: both are float evaluations of the same affine map, with entries
                // computed by different routes (double inside, rounded to float).
                EXPECT_NEAR(thesis.x, ours.x, 1e-5f) << d.theta << " " << d.phi << " " << depth;
                EXPECT_NEAR(thesis.y, ours.y, 1e-5f) << d.theta << " " << d.phi << " " << depth;
                EXPECT_EQ(thesis.w, 1.0f);
            }
            // The README's ratios ("Rectified images"): d / b = depth tan(theta) cos(phi), c / a = depth tan(theta) sin(phi)
            // (m[3][0] / m[0][0] = d / b, m[3][1] / m[1][1] = c / a).
            const float tan_theta = std::min(std::tan(d.theta), 1000.0f);  // the documented clamp
            const float scale = std::max(1.0f, depth * tan_theta);  // relative tolerance base
            EXPECT_NEAR(m[3][0] / m[0][0], depth * tan_theta * std::cos(d.phi), 1e-5f * scale);
            EXPECT_NEAR(m[3][1] / m[1][1], depth * tan_theta * std::max(0.0f, std::sin(d.phi)),
                        1e-5f * scale);
        }
    }
}

TEST(Projection, TopCornerAtLowerLeftForFirstQuadrant) {
    for (const Direction& d : views()) {
        float phi = d.phi - 2.0f * kPi * std::floor(d.phi / (2.0f * kPi));
        if (phi > 0.5f * kPi) continue;
        for (float depth : kDepths) {
            const glm::vec2 xy = rectifyingProjection(d.theta, d.phi, depth).apply({0, 0, depth});
            EXPECT_NEAR(xy.x, 0.0f, 1e-5f);  // as in CornersFillTheUnitSquare
            EXPECT_NEAR(xy.y, 0.0f, 1e-5f);
        }
    }
}

TEST(Projection, ParametersRoundTrip) {
    for (const Direction& d : views()) {
        const RectifyingProjection p = rectifyingProjection(d.theta, d.phi, 0.15f);
        const RectifyingProjection q = RectifyingProjection::fromParameters(p.parameters());
        EXPECT_EQ(q.parameters(), p.parameters());
        const auto a = p.parameters();
        EXPECT_EQ(a[0], p.sx);
        EXPECT_EQ(a[1], p.sy);
        EXPECT_EQ(a[2], p.tx);
        EXPECT_EQ(a[3], p.ty);
        EXPECT_EQ(a[4], p.ox);
        EXPECT_EQ(a[5], p.oy);
        for (const glm::vec3& c : corners(0.15f)) {
            const glm::vec3 back = q.unproject(q.apply(c), c.z);
            // Relative to the shear: unproject divides by sx ~ 1 / (1 + |tx| depth).
            const float tol = 1e-5f * (1.0f + std::abs(p.tx) + std::abs(p.ty));
            EXPECT_NEAR(back.x, c.x, tol);
            EXPECT_NEAR(back.y, c.y, tol);
            EXPECT_EQ(back.z, c.z);
        }
    }
    EXPECT_THROW(RectifyingProjection::fromParameters({0, 1, 0, 0, 0, 0}), Error);
    EXPECT_THROW(RectifyingProjection::fromParameters({1, -1, 0, 0, 0, 0}), Error);
    EXPECT_THROW(RectifyingProjection::fromParameters({1, 1, NAN, 0, 0, 0}), Error);
}

TEST(Projection, GrazingViewsStayFinite) {
    for (float theta : {radians(89.9f), radians(89.99f), 0.5f * kPi, 0.5f * kPi + 1e-6f}) {
        for (int j = 0; j < 36; ++j) {
            const float phi = radians(10.0f * float(j));
            const RectifyingProjection p = rectifyingProjection(theta, phi, 0.15f);
            for (float value : p.parameters())
                EXPECT_TRUE(std::isfinite(value)) << theta << " " << phi;
            EXPECT_GT(p.sx, 0.0f);
            EXPECT_GT(p.sy, 0.0f);
            for (const glm::vec3& c : corners(0.15f)) {
                const glm::vec2 xy = p.apply(c);
                EXPECT_GE(xy.x, -1e-5f);  // as in CornersFillTheUnitSquare
                EXPECT_LE(xy.x, 1.0f + 1e-5f);
                EXPECT_GE(xy.y, -1e-5f);
                EXPECT_LE(xy.y, 1.0f + 1e-5f);
            }
            if (phi <= 0.5f * kPi) {
                for (const auto& row : thesisProjectionMatrix(theta, phi, 0.15f)) {
                    for (float value : row)
                        EXPECT_TRUE(std::isfinite(value)) << theta << " " << phi;
                }
            }
        }
    }
}

TEST(Projection, BadInputIsRefused) {
    EXPECT_THROW(rectifyingProjection(0.3f, 0.0f, -0.1f), Error);
    EXPECT_THROW(rectifyingProjection(NAN, 0.0f, 0.1f), Error);
    EXPECT_THROW(rectifyingProjection(0.3f, INFINITY, 0.1f), Error);
    EXPECT_THROW(rectifyingProjection(-0.1f, 0.0f, 0.1f), Error);
    EXPECT_THROW(rectifyingProjection(2.0f, 0.0f, 0.1f), Error);
    EXPECT_THROW(thesisProjectionMatrix(0.3f, 0.0f, -1.0f), Error);
}

}  // namespace
}  // namespace btf
