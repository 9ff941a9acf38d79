// The direction sets and their lookups (core/directions.h): order, nearest direction, the
// interpolating triple (validity, reproduction, continuity, the horizon band) and the index
// map, for every named set (the properties the thesis set has are tests for every set);
// the named sets' rings and the btf:directions attribute.
#include "core/directions.h"

#include "core/error.h"
#include "core/math.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

namespace btf {
namespace {

constexpr float kTwoPi = 2.0f * kPi;

float angleBetween(const glm::vec3& a, const glm::vec3& b) {
    // atan2 form: accurate for the tiny angles the reproduction test measures.
    return std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b));
}

class Directions : public ::testing::TestWithParam<std::string> {
protected:
    const DirectionSet set = DirectionSet::named(GetParam());

    glm::vec3 vec(int i) const { return set.direction(i).vector(); }
    int bruteForceNearest(const glm::vec3& w) const {
        int best = 0;
        for (int i = 1; i < set.count(); ++i) {
            if (glm::dot(w, vec(i)) > glm::dot(w, vec(best))) best = i;
        }
        return best;
    }
    glm::vec3 blend(const DirectionTriple& t) const {
        glm::vec3 sum(0.0f);
        for (int k = 0; k < 3; ++k) sum += t.weight[size_t(k)] * vec(t.index[size_t(k)]);
        return sum;
    }
    const DirectionRing& outer() const { return set.rings().back(); }

    // Dense query set: theta from 0 to 90 degrees inclusive, phi over several turns either
    // side of [0, 2 pi) so wrapping is exercised, plus the exact seam values.
    struct Query {
        float theta, phi;
    };
    std::vector<Query> sweep() const {
        std::vector<Query> q;
        constexpr int kTheta = 181, kPhi = 193;  // odd counts: samples fall off the ring grid
        std::vector<float> thetas;
        for (int i = 0; i < kTheta; ++i)
            thetas.push_back(float(i) / float(kTheta - 1) * 0.5f * kPi);
        // The sliver between the outer polygon's edges (which bow towards the pole) and the
        // outer ring.
        for (float below : {0.03f, 0.015f, 0.005f, 0.0001f})
            thetas.push_back(radians(outer().theta_degrees - below));
        for (float theta : thetas) {
            for (int j = 0; j < kPhi; ++j) {
                q.push_back({theta, (float(j) / float(kPhi) * 3.0f - 1.0f) * kTwoPi});
            }
            for (float phi :
                 {0.0f, kTwoPi, -kTwoPi, -1e-7f, kTwoPi - 1e-6f, 3.0f * kTwoPi + 0.1f}) {
                q.push_back({theta, phi});
            }
        }
        return q;
    }

    // Colatitude at azimuth phi of the outer ring's polygon (the great circle through the two
    // outer-ring directions bracketing phi), computed from the set alone.
    float outerBoundaryTheta(float phi) const {
        const int n = outer().phi_count;
        const int start = set.count() - n;
        float wrapped = phi - kTwoPi * std::floor(phi / kTwoPi);
        float local = wrapped - radians(outer().phi_offset_degrees);
        if (local < 0.0f) local += kTwoPi;
        const int i = std::min(int(local / (kTwoPi / float(n))), n - 1);
        const glm::vec3 normal = glm::cross(vec(start + i), vec(start + (i + 1) % n));
        // Point (sin t cos p, sin t sin p, cos t) on the plane: tan t = -n_z / (n_xy . (cos p,
        // sin p)).
        const float horizontal = normal.x * std::cos(wrapped) + normal.y * std::sin(wrapped);
        return std::atan2(normal.z, -horizontal);
    }
};

TEST_P(Directions, SetIsItsRingsInOrder) {
    int index = 0;
    for (int ring = 0; ring < set.ringCount(); ++ring) {
        const DirectionRing& r = set.rings()[size_t(ring)];
        EXPECT_EQ(set.ringStart(ring), index);
        for (int j = 0; j < r.phi_count; ++j, ++index) {
            const Direction d = set.direction(index);
            // 1e-6 rad: float rounding of angles below 2 pi.
            EXPECT_NEAR(d.theta, radians(r.theta_degrees), 1e-6f) << index;
            EXPECT_NEAR(d.phi,
                        radians(r.phi_offset_degrees) + kTwoPi * float(j) / float(r.phi_count),
                        1e-6f)
                << index;
            EXPECT_GE(d.phi, 0.0f);
            EXPECT_LT(d.phi, kTwoPi);
            EXPECT_EQ(d.theta, set.directions()[size_t(index)].theta);
            EXPECT_NEAR(glm::length(d.vector()), 1.0f, 1e-6f);  // float rounding of a unit vector
            EXPECT_EQ(set.find(degrees(d.theta), degrees(d.phi) + 360.0f), index);
        }
    }
    EXPECT_EQ(index, set.count());
    EXPECT_EQ(int(set.directions().size()), set.count());
    EXPECT_THROW(set.direction(-1), Error);
    EXPECT_THROW(set.direction(set.count()), Error);
    EXPECT_EQ(set.find(89.0f, 0.0f), -1);
}

TEST_P(Directions, AttributeRoundTrips) {
    const DirectionSet back = DirectionSet::fromAttribute(set.attribute());
    EXPECT_EQ(back, set);
    EXPECT_EQ(back.name(), set.name());
    EXPECT_EQ(back.attribute(), set.attribute());
}

TEST_P(Directions, NearestAgreesWithBruteForce) {
    for (const Query& q : sweep()) {
        const float theta = std::clamp(q.theta, 0.0f, 0.5f * kPi);
        const glm::vec3 w = sphericalDirection(theta, q.phi);
        const int got = set.nearest(q.theta, q.phi);
        const int expected = bruteForceNearest(w);
        ASSERT_GE(got, 0);
        ASSERT_LT(got, set.count());
        // Equal up to ties: compare the dot products (1e-6: float rounding of a dot product).
        EXPECT_NEAR(glm::dot(w, vec(got)), glm::dot(w, vec(expected)), 1e-6f)
            << q.theta << " " << q.phi;
        EXPECT_EQ(set.nearest(w), got) << q.theta << " " << q.phi;
    }
    // Vector form: any length, any hemisphere, against brute force.
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> uni(-2.0f, 2.0f);
    for (int i = 0; i < 20000; ++i) {
        const glm::vec3 w(uni(rng), uni(rng), uni(rng));
        const int got = set.nearest(w);
        EXPECT_NEAR(glm::dot(w, vec(got)), glm::dot(w, vec(bruteForceNearest(w))),
                    1e-5f);  // |w| <= 3.5
    }
    // Every direction is its own nearest.
    for (int i = 0; i < set.count(); ++i) {
        EXPECT_EQ(set.nearest(set.direction(i).theta, set.direction(i).phi), i);
        EXPECT_EQ(set.nearest(vec(i)), i);
    }
}

TEST_P(Directions, OutOfRangeAndNonFiniteInputsGiveDefinedAnswers) {
    EXPECT_EQ(set.nearest(-0.3f, 1.0f), 0);  // theta clamps to 0
    EXPECT_EQ(set.nearest(2.0f, 0.01f), set.nearest(0.5f * kPi, 0.01f));
    const int nan_index = set.nearest(std::nanf(""), std::nanf(""));
    EXPECT_GE(nan_index, 0);
    EXPECT_LT(nan_index, set.count());
    EXPECT_EQ(set.nearest(glm::vec3(0.0f)), 0);
    const DirectionTriple t = set.nearestThree(std::nanf(""), INFINITY);
    for (int k = 0; k < 3; ++k) {
        EXPECT_TRUE(std::isfinite(t.weight[size_t(k)]));
        EXPECT_GE(t.index[size_t(k)], 0);
        EXPECT_LT(t.index[size_t(k)], set.count());
    }
}

TEST_P(Directions, TripleWeightsAreValid) {
    for (const Query& q : sweep()) {
        const DirectionTriple t = set.nearestThree(q.theta, q.phi);
        float sum = 0.0f;
        for (int k = 0; k < 3; ++k) {
            ASSERT_GE(t.index[size_t(k)], 0);
            ASSERT_LT(t.index[size_t(k)], set.count());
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

TEST_P(Directions, TripleReproducesQueryInsideAndProjectsInHorizonBand) {
    float worst_inside = 0.0f;
    int horizon_count = 0;
    for (const Query& q : sweep()) {
        const DirectionTriple t = set.nearestThree(q.theta, q.phi);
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

TEST_P(Directions, TripleAtSetDirectionsAndPoles) {
    for (int i = 0; i < set.count(); ++i) {
        const DirectionTriple t = set.nearestThree(set.direction(i).theta, set.direction(i).phi);
        const auto it = std::max_element(t.weight.begin(), t.weight.end());
        EXPECT_EQ(t.index[size_t(it - t.weight.begin())], i);
        EXPECT_NEAR(*it, 1.0f, 1e-5f);  // on a vertex up to the rounding of its angles
    }
    for (float phi : {0.0f, 1.0f, 3.0f, -2.0f, 7.0f}) {
        const DirectionTriple pole = set.nearestThree(0.0f, phi);
        const glm::vec3 b = blend(pole);
        EXPECT_NEAR(b.z, 1.0f, 1e-6f);  // the pole itself, float rounding
        const DirectionTriple horizon = set.nearestThree(0.5f * kPi, phi);
        const DirectionTriple beyond = set.nearestThree(2.0f, phi);  // clamped to 90 degrees
        for (int k = 0; k < 3; ++k) {
            EXPECT_EQ(horizon.index[size_t(k)], beyond.index[size_t(k)]);
            EXPECT_EQ(horizon.weight[size_t(k)], beyond.weight[size_t(k)]);
        }
    }
}

TEST_P(Directions, PhiWrapsByFullTurns) {
    for (const Query& q : sweep()) {
        const glm::vec3 reference = blend(set.nearestThree(q.theta, q.phi));
        for (float turns : {-2.0f, -1.0f, 1.0f, 2.0f}) {
            const glm::vec3 shifted = blend(set.nearestThree(q.theta, q.phi + turns * kTwoPi));
            // 1e-5: adding whole turns in float moves phi by up to ~1e-6 rad.
            EXPECT_LT(glm::length(shifted - reference), 1e-5f) << q.theta << " " << q.phi;
        }
    }
}

TEST_P(Directions, HighestWeightIsNearTheNearest) {
    // The containing triangle has the nearest direction among its vertices (so the
    // largest-weight vertex is the nearest or one triangle edge away from it), and in most
    // of the hemisphere it is the nearest itself.
    int same = 0, total = 0, outside = 0;
    for (const Query& q : sweep()) {
        const DirectionTriple t = set.nearestThree(q.theta, q.phi);
        const int k = int(std::max_element(t.weight.begin(), t.weight.end()) - t.weight.begin());
        const int nearest = set.nearest(q.theta, q.phi);
        outside += !(t.index[0] == nearest || t.index[1] == nearest || t.index[2] == nearest);
        same += t.index[size_t(k)] == nearest;
        ++total;
    }
    // The zipper's shorter-edge rule is not Delaunay: between UBO2014's equal, offset rings
    // (12, 12, 12 phis 7.5 degrees apart) a query near a long edge can be nearer a vertex of
    // the next triangle (measured: 188 of 36k sweep queries, 0.5%); the 81-sets have none.
    if (set.count() == 81) {
        EXPECT_EQ(outside, 0);
    } else {
        EXPECT_LT(outside, total / 100);
    }
    // Measured on this sweep: ecke2012-81 94.6%, ubo2003-81 95.5%, ubo2014-151 89.4%; 85%
    // leaves room, and a lookup picking a wrong triangle falls far below.
    EXPECT_GT(same, total * 85 / 100);
    RecordProperty("highest_weight_is_nearest_fraction", std::to_string(double(same) / total));
}

TEST_P(Directions, InterpolationIsContinuous) {
    // A random value per direction, blended with the triple's weights, must change little
    // for a small step: a seam (the triple changing without its weights fading) jumps by
    // the difference of two random values, typically 0.3.
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> uni(0.0f, 1.0f);
    std::vector<float> value(size_t(set.count()));
    for (float& v : value) v = uni(rng);
    auto field = [&](float theta, float phi) {
        const DirectionTriple t = set.nearestThree(theta, phi);
        float f = 0.0f;
        for (int k = 0; k < 3; ++k) f += t.weight[size_t(k)] * value[size_t(t.index[size_t(k)])];
        return f;
    };
    // Worst change of the field over a sweep of steps of length `step` (radians), along phi
    // across the 0 / 2 pi seam at many theta, and along theta from the pole through the
    // outer ring to 90 degrees at many phi.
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
    // The thesis triangulation's smallest altitude is 11.4 degrees (0.2 rad), so one weight
    // moves by at most about kStep / 0.2 = 1e-3 and the field (values in [0, 1], weights
    // summing to 1) by at most 3 of those: 3e-3; twice that for the gnomonic map's stretch
    // away from a triangle's centre: 6e-3. Altitudes shrink with the smallest ring gap
    // (17 degrees there), so the bound grows by 17 / gap. Float noise is ~1e-6.
    float gap = 90.0f;
    for (int k = 1; k < set.ringCount(); ++k)
        gap = std::min(
            gap, set.rings()[size_t(k)].theta_degrees - set.rings()[size_t(k - 1)].theta_degrees);
    const float max_change = 6e-3f * 17.0f / gap;
    const float worst = worstChange(kStep);
    // A continuous field's worst change halves with the step; a seam's does not.
    const float worst_half = worstChange(0.5f * kStep);
    EXPECT_LT(worst_half, 0.75f * worst);
    EXPECT_LT(worst, max_change);
    RecordProperty("worst_step_change", std::to_string(worst));
}

TEST_P(Directions, IndexMapMatchesNearestThreeAtTexelCentres) {
    const int width = 96, height = 40;
    const Image map = set.buildIndexMap(width, height);
    ASSERT_EQ(map.width, width);
    ASSERT_EQ(map.height, height);
    ASSERT_EQ(map.channels, 6);
    for (int y = 0; y < height; ++y) {
        // Same float expressions as documented: texel centres, row 0 at theta = 0.
        const float theta = (float(y) + 0.5f) / float(height) * (0.5f * kPi);
        for (int x = 0; x < width; ++x) {
            const float phi = (float(x) + 0.5f) / float(width) * kTwoPi;
            const DirectionTriple t = set.nearestThree(theta, phi);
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
    EXPECT_THROW(set.buildIndexMap(0, 4), Error);
    EXPECT_THROW(set.buildIndexMap(4, -1), Error);
}

INSTANTIATE_TEST_SUITE_P(Sets, Directions, ::testing::ValuesIn(DirectionSet::knownNames()),
                         [](const auto& test_param) {
                             std::string n = test_param.param;
                             for (char& c : n)
                                 if (c == '-') c = '_';
                             return n;
                         });

// The default set is the thesis's table 3.2a, and the free functions look it up.
TEST(DirectionSets, DefaultIsTheThesisSet) {
    const DirectionSet set;
    EXPECT_TRUE(set.isThesis());
    EXPECT_EQ(set.name(), "ecke2012-81");
    EXPECT_EQ(set.count(), kDirectionCount);
    EXPECT_EQ(set.attribute(),
              "ecke2012-81: theta 0,17,34,51,68,85 deg with 1,6,12,18,20,24 phi steps, "
              "theta-major, phi ascending from 0");
    ASSERT_EQ(int(directions().size()), kDirectionCount);
    for (int i = 0; i < kDirectionCount; ++i) EXPECT_EQ(direction(i).phi, set.direction(i).phi);
    EXPECT_EQ(nearestDirection(0.3f, 1.0f), set.nearest(0.3f, 1.0f));
}

TEST(DirectionSets, NamedSetsHaveTheirCounts) {
    EXPECT_EQ(DirectionSet::ubo2003().count(), 81);
    EXPECT_EQ(DirectionSet::ubo2003().rings()[1].theta_degrees, 15.0f);
    EXPECT_EQ(DirectionSet::ubo2014().count(), 151);
    EXPECT_EQ(DirectionSet::ubo2014().ringCount(), 10);
    EXPECT_FALSE(DirectionSet::ubo2003().isThesis());
    EXPECT_NE(DirectionSet::ubo2003(), DirectionSet::thesis());
    EXPECT_EQ(DirectionSet::named("ubo2014-151"), DirectionSet::ubo2014());
    EXPECT_THROW(DirectionSet::named("ubo2015"), Error);
}

TEST(DirectionSets, BadRingsAndAttributesAreRefused) {
    using R = std::vector<DirectionRing>;
    EXPECT_THROW(DirectionSet("x", R{{0, 1, 0}}), Error);                          // one ring
    EXPECT_THROW(DirectionSet("x", R{{5, 1, 0}, {20, 6, 0}}), Error);              // no pole
    EXPECT_THROW(DirectionSet("x", R{{0, 1, 0}, {20, 2, 0}}), Error);              // too few phis
    EXPECT_THROW(DirectionSet("x", R{{0, 1, 0}, {20, 6, 0}, {10, 6, 0}}), Error);  // falling
    EXPECT_THROW(DirectionSet("x", R{{0, 1, 0}, {90, 6, 0}}), Error);              // at 90
    EXPECT_THROW(DirectionSet("x", R{{0, 1, 0}, {20, 6, 60}}), Error);             // offset >= step
    EXPECT_THROW(DirectionSet("x", R{{0, 1, 0}, {40, 3, 0}, {45, 3, 0}}), Error);  // dips
    EXPECT_NO_THROW(DirectionSet("mine-19", R{{0, 1, 0}, {30, 6, 0}, {60, 12, 15}}));
    for (const char* bad :
         {"", "ecke2012-81", "x: theta 0,20 deg", "x: theta 0,20 deg with 1 phi steps, theta-major",
          "x: theta 0,20 deg with 1,6.5 phi steps, theta-major",
          "ubo2003-81: theta 0,17,34,51,68,85 deg with 1,6,12,18,20,24 phi steps, theta-major"}) {
        EXPECT_THROW(DirectionSet::fromAttribute(bad), Error) << bad;
    }
    // The raw BTF's older label reads as the thesis set.
    EXPECT_TRUE(DirectionSet::fromAttribute("thesis-81: theta 0,17,34,51,68,85 deg with "
                                            "1,6,12,18,20,24 phi steps, theta-major")
                    .isThesis());
}

}  // namespace
}  // namespace btf
