// The direction set and its lookups (core/directions.h): order, nearest direction, the
// interpolating triple (validity, reproduction, continuity) and the index map.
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

constexpr float kTwoPi = 2.0f * kPi;

float angleBetween(const glm::vec3& a, const glm::vec3& b) {
    // atan2 form: accurate for the tiny angles the reproduction test measures.
    return std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b));
}

int bruteForceNearest(const glm::vec3& w) {
    int best = 0;
    for (int i = 1; i < kDirectionCount; ++i) {
        if (glm::dot(w, direction(i).vector()) > glm::dot(w, direction(best).vector())) best = i;
    }
    return best;
}

glm::vec3 blend(const DirectionTriple& t) {
    glm::vec3 sum(0.0f);
    for (int k = 0; k < 3; ++k) sum += t.weight[size_t(k)] * direction(t.index[size_t(k)]).vector();
    return sum;
}

// Dense query set: theta from 0 to 90 degrees inclusive, phi over several turns either side
// of [0, 2 pi) so wrapping is exercised, plus the exact seam values.
struct Query {
    float theta, phi;
};
std::vector<Query> sweep() {
    std::vector<Query> q;
    constexpr int kTheta = 181, kPhi = 193;  // odd counts: samples fall off the ring grid
    std::vector<float> thetas;
    for (int i = 0; i < kTheta; ++i) thetas.push_back(float(i) / float(kTheta - 1) * 0.5f * kPi);
    // The sliver between the outer polygon's edges (which bow to 84.96 degrees) and the
    // 85 degree ring.
    for (float degrees : {84.97f, 84.985f, 84.995f, 84.9999f}) thetas.push_back(radians(degrees));
    for (float theta : thetas) {
        for (int j = 0; j < kPhi; ++j) {
            q.push_back({theta, (float(j) / float(kPhi) * 3.0f - 1.0f) * kTwoPi});
        }
        for (float phi : {0.0f, kTwoPi, -kTwoPi, -1e-7f, kTwoPi - 1e-6f, 3.0f * kTwoPi + 0.1f}) {
            q.push_back({theta, phi});
        }
    }
    return q;
}

// Colatitude at azimuth phi of the outer ring's polygon (the great circle through the two
// outer-ring directions bracketing phi), computed from the set alone.
float outerBoundaryTheta(float phi) {
    const int start = kDirectionCount - kRingPhiCount.back();
    const int n = kRingPhiCount.back();
    float wrapped = phi - kTwoPi * std::floor(phi / kTwoPi);
    const int i = std::min(int(wrapped / (kTwoPi / float(n))), n - 1);
    const glm::vec3 normal =
        glm::cross(direction(start + i).vector(), direction(start + (i + 1) % n).vector());
    // Point (sin t cos p, sin t sin p, cos t) on the plane: tan t = -n_z / (n_xy . (cos p, sin p)).
    const float horizontal = normal.x * std::cos(wrapped) + normal.y * std::sin(wrapped);
    return std::atan2(normal.z, -horizontal);
}

TEST(Directions, SetIsTheThesisTableInOrder) {
    ASSERT_EQ(int(directions().size()), kDirectionCount);
    int index = 0;
    for (int ring = 0; ring < kThetaRingCount; ++ring) {
        const int n = kRingPhiCount[size_t(ring)];
        for (int j = 0; j < n; ++j, ++index) {
            const Direction d = direction(index);
            // 1e-6 rad: float rounding of angles below 2 pi.
            EXPECT_NEAR(d.theta, radians(kRingThetaDegrees[size_t(ring)]), 1e-6f) << index;
            EXPECT_NEAR(d.phi, kTwoPi * float(j) / float(n), 1e-6f) << index;
            EXPECT_GE(d.phi, 0.0f);
            EXPECT_LT(d.phi, kTwoPi);
            EXPECT_EQ(d.theta, directions()[size_t(index)].theta);
            EXPECT_NEAR(glm::length(d.vector()), 1.0f, 1e-6f);  // float rounding of a unit vector
        }
    }
    EXPECT_EQ(index, kDirectionCount);
    EXPECT_THROW(direction(-1), Error);
    EXPECT_THROW(direction(kDirectionCount), Error);
}

TEST(Directions, NearestAgreesWithBruteForce) {
    for (const Query& q : sweep()) {
        const float theta = std::clamp(q.theta, 0.0f, 0.5f * kPi);
        const glm::vec3 w = sphericalDirection(theta, q.phi);
        const int got = nearestDirection(q.theta, q.phi);
        const int expected = bruteForceNearest(w);
        ASSERT_GE(got, 0);
        ASSERT_LT(got, kDirectionCount);
        // Equal up to ties: compare the dot products (1e-6: float rounding of a dot product).
        EXPECT_NEAR(glm::dot(w, direction(got).vector()), glm::dot(w, direction(expected).vector()),
                    1e-6f)
            << q.theta << " " << q.phi;
        EXPECT_EQ(nearestDirection(w), got) << q.theta << " " << q.phi;
    }
    // Vector form: any length, any hemisphere, against brute force.
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> uni(-2.0f, 2.0f);
    for (int i = 0; i < 20000; ++i) {
        const glm::vec3 w(uni(rng), uni(rng), uni(rng));
        const int got = nearestDirection(w);
        EXPECT_NEAR(glm::dot(w, direction(got).vector()),
                    glm::dot(w, direction(bruteForceNearest(w)).vector()), 1e-5f);  // |w| <= 3.5
    }
    // Every direction is its own nearest.
    for (int i = 0; i < kDirectionCount; ++i) {
        EXPECT_EQ(nearestDirection(direction(i).theta, direction(i).phi), i);
        EXPECT_EQ(nearestDirection(direction(i).vector()), i);
    }
}

TEST(Directions, OutOfRangeAndNonFiniteInputsGiveDefinedAnswers) {
    EXPECT_EQ(nearestDirection(-0.3f, 1.0f), 0);  // theta clamps to 0
    EXPECT_EQ(nearestDirection(2.0f, 0.01f), nearestDirection(0.5f * kPi, 0.01f));
    const int nan_index = nearestDirection(std::nanf(""), std::nanf(""));
    EXPECT_GE(nan_index, 0);
    EXPECT_LT(nan_index, kDirectionCount);
    EXPECT_EQ(nearestDirection(glm::vec3(0.0f)), 0);
    const DirectionTriple t = nearestThree(std::nanf(""), INFINITY);
    for (int k = 0; k < 3; ++k) {
        EXPECT_TRUE(std::isfinite(t.weight[size_t(k)]));
        EXPECT_GE(t.index[size_t(k)], 0);
        EXPECT_LT(t.index[size_t(k)], kDirectionCount);
    }
}

TEST(Directions, TripleWeightsAreValid) {
    for (const Query& q : sweep()) {
        const DirectionTriple t = nearestThree(q.theta, q.phi);
        float sum = 0.0f;
        for (int k = 0; k < 3; ++k) {
            ASSERT_GE(t.index[size_t(k)], 0);
            ASSERT_LT(t.index[size_t(k)], kDirectionCount);
            EXPECT_GE(t.weight[size_t(k)], 0.0f);
            EXPECT_LE(t.weight[size_t(k)], 1.0f);
            sum += t.weight[size_t(k)];
        }
        EXPECT_NEAR(sum, 1.0f, 1e-6f);  // renormalized in float: a few ulps
        EXPECT_NE(t.index[0], t.index[1]);
        EXPECT_NE(t.index[1], t.index[2]);
        EXPECT_NE(t.index[0], t.index[2]);
    }
}

TEST(Directions, TripleReproducesQueryInsideAndProjectsInHorizonBand) {
    float worst_inside = 0.0f;
    int horizon_count = 0;
    for (const Query& q : sweep()) {
        const DirectionTriple t = nearestThree(q.theta, q.phi);
        const glm::vec3 w = sphericalDirection(q.theta, q.phi);
        const glm::vec3 b = glm::normalize(blend(t));
        const float boundary = outerBoundaryTheta(q.phi);
        // 2e-6 rad margin for deciding which side of the boundary a query lies (rounding).
        if (q.theta <= boundary - 2e-6f) {
            // Inside the triangulated cap. 2e-5 rad: each weight carries float rounding of
            // the 3 x 3 solve, amplified by the inverse's conditioning (thin ring triangles).
            worst_inside = std::max(worst_inside, angleBetween(b, w));
            EXPECT_LT(angleBetween(b, w), 2e-5f) << q.theta << " " << q.phi;
        } else if (q.theta >= boundary + 2e-6f) {
            // Horizon band: projected along the meridian onto the outer polygon, so the
            // blend keeps the azimuth and sits on the boundary.
            ++horizon_count;
            float b_theta, b_phi;
            sphericalAngles(b, b_theta, b_phi);
            EXPECT_NEAR(b_theta, boundary, 2e-5f) << q.theta << " " << q.phi;  // as above
            EXPECT_LT(angleBetween(glm::vec3(b.x, b.y, 0.0f), glm::vec3(w.x, w.y, 0.0f)), 2e-5f);
            EXPECT_EQ(t.weight[2], 0.0f);
        }
    }
    EXPECT_GT(horizon_count, 0);  // the sweep reaches the band (theta up to 90 degrees)
    RecordProperty("worst_inside_angle_rad", std::to_string(worst_inside));
}

TEST(Directions, TripleAtSetDirectionsAndPoles) {
    for (int i = 0; i < kDirectionCount; ++i) {
        const DirectionTriple t = nearestThree(direction(i).theta, direction(i).phi);
        const auto it = std::max_element(t.weight.begin(), t.weight.end());
        EXPECT_EQ(t.index[size_t(it - t.weight.begin())], i);
        EXPECT_NEAR(*it, 1.0f, 1e-5f);  // on a vertex up to the rounding of its angles
    }
    for (float phi : {0.0f, 1.0f, 3.0f, -2.0f, 7.0f}) {
        const DirectionTriple pole = nearestThree(0.0f, phi);
        const glm::vec3 b = blend(pole);
        EXPECT_NEAR(b.z, 1.0f, 1e-6f);  // the pole itself, float rounding
        const DirectionTriple horizon = nearestThree(0.5f * kPi, phi);
        const DirectionTriple beyond = nearestThree(2.0f, phi);  // clamped to 90 degrees
        for (int k = 0; k < 3; ++k) {
            EXPECT_EQ(horizon.index[size_t(k)], beyond.index[size_t(k)]);
            EXPECT_EQ(horizon.weight[size_t(k)], beyond.weight[size_t(k)]);
        }
    }
}

TEST(Directions, PhiWrapsByFullTurns) {
    for (const Query& q : sweep()) {
        const glm::vec3 reference = blend(nearestThree(q.theta, q.phi));
        for (float turns : {-2.0f, -1.0f, 1.0f, 2.0f}) {
            const glm::vec3 shifted = blend(nearestThree(q.theta, q.phi + turns * kTwoPi));
            // 1e-5: adding whole turns in float moves phi by up to ~1e-6 rad.
            EXPECT_LT(glm::length(shifted - reference), 1e-5f) << q.theta << " " << q.phi;
        }
    }
}

TEST(Directions, HighestWeightIsNearTheNearest) {
    // The containing triangle has the nearest direction among its vertices (so the
    // largest-weight vertex is the nearest or one triangle edge away from it), and in most
    // of the hemisphere it is the nearest itself.
    int same = 0, total = 0;
    for (const Query& q : sweep()) {
        const DirectionTriple t = nearestThree(q.theta, q.phi);
        const int k = int(std::max_element(t.weight.begin(), t.weight.end()) - t.weight.begin());
        const int nearest = nearestDirection(q.theta, q.phi);
        EXPECT_TRUE(t.index[0] == nearest || t.index[1] == nearest || t.index[2] == nearest)
            << q.theta << " " << q.phi;
        same += t.index[size_t(k)] == nearest;
        ++total;
    }
    // Measured 94% over a 900 x 1440 (theta, phi) grid; 90% leaves room for this sweep.
    EXPECT_GT(same, total * 9 / 10);
    RecordProperty("highest_weight_is_nearest_fraction", std::to_string(double(same) / total));
}

TEST(Directions, InterpolationIsContinuous) {
    // A random value per direction, blended with the triple's weights, must change little
    // for a small step: a seam (the triple changing without its weights fading) jumps by
    // the difference of two random values, typically 0.3.
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> uni(0.0f, 1.0f);
    std::array<float, kDirectionCount> value;
    for (float& v : value) v = uni(rng);
    auto field = [&](float theta, float phi) {
        const DirectionTriple t = nearestThree(theta, phi);
        float f = 0.0f;
        for (int k = 0; k < 3; ++k) f += t.weight[size_t(k)] * value[size_t(t.index[size_t(k)])];
        return f;
    };
    // Worst change of the field over a sweep of steps of length `step` (radians), along phi
    // across the 0 / 2 pi seam at many theta, and along theta from the pole through 85 to 90
    // degrees at many phi.
    auto worstChange = [&](float step) {
        float worst = 0.0f;
        for (int i = 0; i <= 300; ++i) {
            const float theta = float(i) / 300.0f * 0.5f * kPi;
            for (float phi = -0.1f; phi < kTwoPi + 0.1f; phi += step) {
                worst = std::max(worst, std::abs(field(theta, phi + step) - field(theta, phi)));
            }
        }
        for (int j = 0; j < 480; ++j) {
            const float phi = float(j) / 480.0f * kTwoPi + 0.0007f;
            for (float theta = 0.0f; theta < 0.5f * kPi; theta += step) {
                worst = std::max(worst, std::abs(field(theta + step, phi) - field(theta, phi)));
            }
        }
        return worst;
    };
    constexpr float kStep = 2e-4f;  // rad
    // The triangulation's smallest altitude is 11.4 degrees (0.2 rad; measured on the
    // construction used here), so one weight moves by at most about kStep / 0.2 = 1e-3 and the
    // field (values in [0, 1], weights summing to 1) by at most 3 of those: 3e-3. Twice that
    // for the gnomonic map's stretch away from a triangle's centre. Float noise is ~1e-6.
    constexpr float kMaxChange = 6e-3f;
    const float worst = worstChange(kStep);
    // A continuous field's worst change halves with the step; a seam's does not.
    const float worst_half = worstChange(0.5f * kStep);
    EXPECT_LT(worst_half, 0.75f * worst);
    EXPECT_LT(worst, kMaxChange);
    RecordProperty("worst_step_change", std::to_string(worst));
}

TEST(Directions, IndexMapMatchesNearestThreeAtTexelCentres) {
    const int width = 96, height = 40;
    const Image map = buildIndexMap(width, height);
    ASSERT_EQ(map.width, width);
    ASSERT_EQ(map.height, height);
    ASSERT_EQ(map.channels, 6);
    for (int y = 0; y < height; ++y) {
        // Same float expressions as documented: texel centres, row 0 at theta = 0.
        const float theta = (float(y) + 0.5f) / float(height) * (0.5f * kPi);
        for (int x = 0; x < width; ++x) {
            const float phi = (float(x) + 0.5f) / float(width) * kTwoPi;
            const DirectionTriple t = nearestThree(theta, phi);
            for (int k = 0; k < 3; ++k) {
                EXPECT_EQ(map.at(x, y, k), float(t.index[size_t(k)])) << x << " " << y;
                EXPECT_EQ(map.at(x, y, 3 + k), t.weight[size_t(k)]) << x << " " << y;
            }
        }
    }
    // Row 0 is the pole side: the pole carries the largest weight there.
    for (int x = 0; x < width; ++x) {
        float pole_weight = 0.0f;
        for (int k = 0; k < 3; ++k) {
            if (map.at(x, 0, k) == 0.0f) pole_weight = map.at(x, 0, 3 + k);
        }
        EXPECT_GT(pole_weight, 0.5f);
    }
    EXPECT_THROW(buildIndexMap(0, 4), Error);
    EXPECT_THROW(buildIndexMap(4, -1), Error);
}

}  // namespace
}  // namespace btf
