// Relief map: the triangulated surface and its normals (README, "Surface"), relaxed cone ratios
// (thesis algorithms 1 and 2, fig. 3.4), and relaxed cone stepping (thesis fig. 3.3) against a
// dense linear search.
#include "core/relief_map.h"

#include "core/error.h"
#include "core/math.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace btf {
namespace {

// Sum of random Gaussian bumps (a fifth of them dents), rescaled to [0, 1]: a smooth field.
Image bumpField(int w, int h, unsigned seed, int bumps) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    std::vector<glm::vec4> b(bumps);  // centre u, v, radius, amplitude
    for (auto& x : b)
        x = {unit(rng), unit(rng), 0.05f + 0.15f * unit(rng),
             unit(rng) < 0.8f ? unit(rng) : -0.5f * unit(rng)};
    Image img(w, h, 1);
    float lo = 1e30f, hi = -1e30f;
    for (int j = 0; j < h; ++j) {
        for (int i = 0; i < w; ++i) {
            const float u = float(i) / float(w - 1), v = 1.0f - float(j) / float(h - 1);
            float s = 0.0f;
            for (const auto& x : b)
                s += x.w * std::exp(-((u - x.x) * (u - x.x) + (v - x.y) * (v - x.y)) / (x.z * x.z));
            img.at(i, j) = s;
            lo = std::min(lo, s);
            hi = std::max(hi, s);
        }
    }
    for (float& s : img.data) s = (s - lo) / (hi - lo);
    return img;
}

// Independent uniform heights: the roughest field, every sample a peak or a pit.
Image noiseField(int w, int h, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    Image img(w, h, 1);
    for (float& s : img.data) s = unit(rng);
    return img;
}

glm::vec3 rayDirection(float elevation_deg, float azimuth_deg) {
    const float e = radians(elevation_deg), a = radians(azimuth_deg);
    return {std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), -std::sin(e)};
}

// (u, v) of sample (i, j).
glm::vec2 sampleUv(const ReliefMap& m, int i, int j) {
    return {float(i) * m.spacingU(), 1.0f - float(j) * m.spacingV()};
}

// The README's "Surface" formula, written independently of the library: cell (i, k) of a non-tiled
// map, local (fu, fv).
float surfaceFormula(const Image& h, int i, int k, float fu, float fv) {
    const int j0 = h.height - 1 - k, j1 = j0 - 1;
    const float h00 = h.at(i, j0), h10 = h.at(i + 1, j0), h01 = h.at(i, j1), h11 = h.at(i + 1, j1);
    if (fu >= fv) return h00 + fu * (h10 - h00) + fv * (h11 - h10);
    return h00 + fv * (h01 - h00) + fu * (h11 - h01);
}

// Dense linear search: 20000 steps over the ray's path through the volume (for the 64-sample
// maps below at most 1/250 of a sample spacing horizontally), then 30 halvings.
std::optional<ReliefHit> linearReference(const ReliefMap& map, const glm::vec3& entry,
                                         const glm::vec3& dir) {
    return traceLinear(map, entry, dir, 20000, 30);
}

// Whether a ray's first hit is well defined, so that any correct search must find it:
// - shifting the ray up or down by 1e-3 height units moves the linear-search hit by less than
//   half a sample spacing (not a near-tangent approach, where float rounding decides), and
// - after the hit the ray stays in the solid for at least 1/8 of a sample spacing of
//   horizontal travel (it does not just graze a ridge or peak). Relaxed cone ratios are
//   computed on the sample grid (thesis algorithm 2 looks at samples and at the heights a step
//   beyond them), so a sliver of solid thinner than a spacing, cut off a ridge between samples,
//   can lie inside a cone; the stepper's minimum step (kMinStepSamples = 1/64 spacing) can also
//   cross one. Measured on white-noise fields (the worst case, 16 fields x 2 x 500 rays): with
//   1/16 two rays missed such slivers, with 1/8 none; smooth fields had none at all.
bool wellDefined(const ReliefMap& map, const glm::vec3& entry, const glm::vec3& dir,
                 const std::optional<ReliefHit>& ref) {
    const float spacing = std::min(map.spacingU(), map.spacingV());
    const glm::vec3 shift(0.0f, 0.0f, 1e-3f * map.depth);
    for (float sign : {1.0f, -1.0f}) {
        const auto moved = linearReference(map, entry + sign * shift, dir);
        if (moved.has_value() != ref.has_value()) return false;
        if (ref && glm::length(moved->position - ref->position) > 0.5f * spacing) return false;
    }
    if (!ref) return true;
    const float run = std::sqrt(dir.x * dir.x + dir.y * dir.y);
    if (run == 0.0f) return true;  // a vertical ray stays in the solid
    constexpr int kChecks = 64;
    for (int n = 1; n <= kChecks; ++n) {
        const glm::vec3 p = ref->position + (0.125f * spacing * float(n) / kChecks / run) * dir;
        if (p.z <= 0.0f) return true;
        if (p.z > map.depth * map.heightAt(p.x, p.y)) return false;
    }
    return true;
}

struct RayStats {
    int rays = 0;
    int compared = 0;
    int agree = 0;
};

RayStats compareRays(const ReliefMap& map, unsigned seed, int rays, float min_elev,
                     float max_elev) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    RayStats s;
    for (int n = 0; n < rays; ++n) {
        const glm::vec3 entry(unit(rng), unit(rng), map.depth);
        const glm::vec3 dir =
            rayDirection(min_elev + (max_elev - min_elev) * unit(rng), 360.0f * unit(rng));
        ++s.rays;
        const auto ref = linearReference(map, entry, dir);
        if (!wellDefined(map, entry, dir, ref)) continue;
        ++s.compared;
        const auto cone = traceRelief(map, entry, dir, 4000, 30);
        // Tolerance 1e-4 (volume units): both searches halve a bracket of the same sign
        // change of (ray height - surface height) 30 times, so they agree to float rounding
        // of the ray parameter (~1e-6 of the path) unless one found another crossing, which
        // for a well-defined first hit is at least 1/8 of a sample spacing (about 1/500) away.
        bool ok = cone.has_value() == ref.has_value();
        if (ok && ref) ok = glm::length(cone->position - ref->position) < 1e-4f;
        s.agree += ok;
        if (!ok)
            ADD_FAILURE() << "ray " << n << " entry (" << entry.x << ", " << entry.y << ") dir ("
                          << dir.x << ", " << dir.y << ", " << dir.z << "): linear "
                          << (ref ? "hit" : "miss") << ", cone " << (cone ? "hit" : "miss");
    }
    return s;
}

void expectConeMatchesLinear(float min_elev, float max_elev, unsigned seed) {
    for (int field = 0; field < 4; ++field) {
        const bool smooth = field % 2 == 0;
        const Image hf =
            smooth ? bumpField(64, 64, seed + field, 12) : noiseField(64, 64, seed + field);
        for (bool tiled : {false, true}) {
            const ReliefMap map = buildReliefMap(hf, 0.1f, tiled);
            const RayStats s = compareRays(map, seed * 7 + field, 250, min_elev, max_elev);
            SCOPED_TRACE(testing::Message() << (smooth ? "bumps" : "noise") << " tiled " << tiled);
            EXPECT_EQ(s.agree, s.compared);
            // The test must not pass by excluding rays: most first hits are well defined.
            // Measured (16 fields each): at least 99% of rays on smooth fields, 84% (shallow)
            // and 95% (steep) on white noise, where shallow rays graze many peaks.
            EXPECT_GE(s.compared, s.rays * (smooth ? 95 : 80) / 100);
        }
    }
}

}  // namespace

// ---------------------------------------------------------------------------------------
// Surface reconstruction (README, "Surface")

TEST(ReliefSurface, ExactAtSamples) {
    const Image hf = noiseField(9, 7, 1);
    for (bool tiled : {false, true}) {
        const ReliefMap m = buildReliefMap(hf, 0.2f, tiled);
        for (int j = 0; j < hf.height; ++j) {
            for (int i = 0; i < hf.width; ++i) {
                const glm::vec2 uv = sampleUv(m, i, j);
                // u_i = i * spacing rounds to within 1 ulp; times a slope of at most 1 height
                // unit per cell that moves the height by < 1e-6.
                EXPECT_NEAR(m.heightAt(uv.x, uv.y), hf.at(i, j), 1e-6f) << i << ", " << j;
                EXPECT_EQ(m.sampleHeight(i, j), hf.at(i, j));
            }
        }
    }
}

TEST(ReliefSurface, MatchesTriangulationFormula) {
    const Image hf = noiseField(11, 8, 2);
    const ReliefMap m = buildReliefMap(hf, 0.1f, false);
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    for (int n = 0; n < 2000; ++n) {
        const int i = int(unit(rng) * 10.0f) % 10, k = int(unit(rng) * 7.0f) % 7;
        const float fu = unit(rng), fv = unit(rng);
        const float u = (float(i) + fu) / 10.0f, v = (float(k) + fv) / 7.0f;
        // (u, v) -> (fu, fv) round trip loses a few ulps; slopes are < 1 per cell.
        EXPECT_NEAR(m.heightAt(u, v), surfaceFormula(hf, i, k, fu, fv), 2e-6f);
    }
}

TEST(ReliefSurface, LinearAlongEdgesAndContinuousAcrossDiagonal) {
    const Image hf = noiseField(6, 5, 3);
    const ReliefMap m = buildReliefMap(hf, 0.1f, false);
    const float du = m.spacingU(), dv = m.spacingV();
    for (int k = 0; k + 1 < 5; ++k) {
        for (int i = 0; i + 1 < 6; ++i) {
            const int j = 4 - k;
            const float u0 = float(i) * du, v0 = float(k) * dv;
            for (float s : {0.125f, 0.5f, 0.875f}) {
                // Bottom edge, left edge and diagonal of the cell: linear between their ends.
                // Tolerance: float rounding of u, v and of the blend (< 1e-6).
                EXPECT_NEAR(m.heightAt(u0 + s * du, v0),
                            (1 - s) * hf.at(i, j) + s * hf.at(i + 1, j), 1e-6f);
                EXPECT_NEAR(m.heightAt(u0, v0 + s * dv),
                            (1 - s) * hf.at(i, j) + s * hf.at(i, j - 1), 1e-6f);
                EXPECT_NEAR(m.heightAt(u0 + s * du, v0 + s * dv),
                            (1 - s) * hf.at(i, j) + s * hf.at(i + 1, j - 1), 1e-6f);
                // Just either side of the diagonal: the two triangles meet there. Heights
                // change by at most 2 per cell (samples in [0, 1]), so points 2e-4 of a cell
                // apart differ by at most 4e-4.
                const float e = 1e-4f;
                EXPECT_NEAR(m.heightAt(u0 + (s + e) * du, v0 + (s - e) * dv),
                            m.heightAt(u0 + (s - e) * du, v0 + (s + e) * dv), 4e-4f);
            }
        }
    }
}

TEST(ReliefSurface, TriangleWeightsReproduceHeight) {
    const Image hf = noiseField(7, 9, 4);
    for (bool tiled : {false, true}) {
        const ReliefMap m = buildReliefMap(hf, 0.1f, tiled);
        std::mt19937 rng(6);
        std::uniform_real_distribution<float> unit(-0.2f, 1.2f);
        for (int n = 0; n < 500; ++n) {
            const float u = unit(rng), v = unit(rng);
            const SurfaceTriangle t = m.triangleAt(u, v);
            float h = 0.0f;
            for (int c = 0; c < 3; ++c) {
                EXPECT_GE(t.weight[c], 0.0f);
                h += t.weight[c] * m.sampleHeight(t.texel[c].x, t.texel[c].y);
            }
            // The weights sum to 1 up to rounding; both forms agree to float rounding.
            EXPECT_NEAR(t.weight[0] + t.weight[1] + t.weight[2], 1.0f, 1e-6f);
            EXPECT_NEAR(h, m.heightAt(u, v), 1e-6f);
        }
    }
}

TEST(ReliefSurface, NormalsUnitUpwardAndBlendedFromVertexNormals) {
    const Image hf = bumpField(16, 12, 5, 6);
    const float depth = 0.3f;
    for (bool tiled : {false, true}) {
        const ReliefMap m = buildReliefMap(hf, depth, tiled);
        const auto vertex_normal = [&](glm::ivec2 t) {
            const float* x = m.texels.texel(t.x, t.y);
            return glm::normalize(glm::vec3(-x[kReliefSlopeU], -x[kReliefSlopeV], 1.0f));
        };
        std::mt19937 rng(7);
        std::uniform_real_distribution<float> unit(0.0f, 1.0f);
        for (int n = 0; n < 500; ++n) {
            const float u = unit(rng), v = unit(rng);
            const glm::vec3 normal = m.normalAt(u, v);
            EXPECT_NEAR(glm::length(normal), 1.0f, 1e-6f);  // float normalize
            EXPECT_GT(normal.z, 0.0f);
            const SurfaceTriangle t = m.triangleAt(u, v);
            glm::vec3 blend(0.0f);
            for (int c = 0; c < 3; ++c) blend += t.weight[c] * vertex_normal(t.texel[c]);
            const glm::vec3 expected = glm::normalize(blend);
            for (int c = 0; c < 3; ++c) EXPECT_NEAR(normal[c], expected[c], 1e-6f);
        }
        // At a sample the normal is that sample's vertex normal.
        const glm::vec2 uv = sampleUv(m, 5, 4);
        const glm::vec3 at_sample = m.normalAt(uv.x, uv.y);
        const glm::vec3 expected = vertex_normal({5, 4});
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(at_sample[c], expected[c], 1e-5f);
    }
}

TEST(ReliefSurface, SlopesOfAPlaneAreExactEverywhere) {
    // height = 0.2 + 0.5 u + 0.25 v: central and one-sided differences are exact on a plane,
    // so every vertex normal, and every blend of them, is the plane's normal.
    const int w = 9, h = 6;
    const float depth = 0.4f;
    Image hf(w, h, 1);
    for (int j = 0; j < h; ++j)
        for (int i = 0; i < w; ++i)
            hf.at(i, j) =
                0.2f + 0.5f * float(i) / float(w - 1) + 0.25f * (1.0f - float(j) / float(h - 1));
    const ReliefMap m = buildReliefMap(hf, depth, false);
    const glm::vec3 plane = glm::normalize(glm::vec3(-depth * 0.5f, -depth * 0.25f, 1.0f));
    for (int j = 0; j < h; ++j) {
        for (int i = 0; i < w; ++i) {
            // Differences of floats in [0, 1] divided by the spacing: ~1e-6 relative.
            EXPECT_NEAR(m.texels.at(i, j, kReliefSlopeU), depth * 0.5f, 1e-5f);
            EXPECT_NEAR(m.texels.at(i, j, kReliefSlopeV), depth * 0.25f, 1e-5f);
        }
    }
    for (float u : {0.0f, 0.33f, 0.71f, 1.0f})
        for (float v : {0.0f, 0.5f, 0.9f})
            for (int c = 0; c < 3; ++c) EXPECT_NEAR(m.normalAt(u, v)[c], plane[c], 1e-5f);
}

TEST(ReliefSurface, TiledWrapsWithPeriodOne) {
    const Image hf = noiseField(8, 6, 8);
    const float depth = 0.2f;
    const ReliefMap m = buildReliefMap(hf, depth, true);
    std::mt19937 rng(9);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    for (int n = 0; n < 200; ++n) {
        const float u = unit(rng), v = unit(rng);
        // Adding 1 or 2 to u, v changes their rounding by ~1 ulp of 2 (2.4e-7 of a period,
        // 2e-6 of a cell); heights move by less than 1e-5.
        EXPECT_NEAR(m.heightAt(u + 1.0f, v), m.heightAt(u, v), 1e-5f);
        EXPECT_NEAR(m.heightAt(u, v - 2.0f), m.heightAt(u, v), 1e-5f);
    }
    // The last cell joins sample W-1 to sample 0 (u = 1 is u = 0).
    const int k = 2, j = 6 - k;  // tiled: v = 1 - j / 6 = k / 6
    const float v = float(k) / 6.0f;
    EXPECT_NEAR(m.heightAt(7.5f / 8.0f, v), 0.5f * (hf.at(7, j) + hf.at(0, j)), 1e-6f);
    EXPECT_NEAR(m.heightAt(1.0f, v), hf.at(0, j), 1e-6f);
    // Slopes wrap: central difference across the seam.
    EXPECT_NEAR(m.texels.at(0, j, kReliefSlopeU), depth * (hf.at(1, j) - hf.at(7, j)) * 8.0f / 2.0f,
                1e-5f);
}

// ---------------------------------------------------------------------------------------
// Cone ratios

TEST(ReliefCones, FlatFieldRatiosAreOne) {
    for (float level : {0.0f, 0.5f, 1.0f}) {
        for (ConeAlgorithm a : {ConeAlgorithm::Corrected, ConeAlgorithm::Original}) {
            const ReliefMap m = buildReliefMap(Image(12, 10, 1, level), 0.1f, false, a);
            for (int j = 0; j < 10; ++j)
                for (int i = 0; i < 12; ++i) EXPECT_EQ(m.sampleConeRatio(i, j), 1.0f);
        }
    }
}

TEST(ReliefCones, SpikeGivesFiniteClampedRatios) {
    const int n = 33;
    for (ConeAlgorithm a : {ConeAlgorithm::Corrected, ConeAlgorithm::Original}) {
        for (float spike : {1.0f, 0.51f}) {
            Image hf(n, n, 1, 0.5f);
            hf.at(16, 16) = spike;
            const ReliefMap m = buildReliefMap(hf, 0.1f, false, a);
            for (int j = 0; j < n; ++j) {
                for (int i = 0; i < n; ++i) {
                    const float c = m.sampleConeRatio(i, j);
                    EXPECT_TRUE(std::isfinite(c));
                    EXPECT_GT(c, 0.0f);
                    EXPECT_LE(c, 1.0f);
                }
            }
            EXPECT_EQ(m.sampleConeRatio(16, 16), 1.0f);  // nothing is higher than the spike
            if (spike == 0.51f) {
                // One spacing (1/32) over 0.01 is 3.1: every cone is clamped to 1.
                for (int j = 0; j < n; ++j)
                    for (int i = 0; i < n; ++i) EXPECT_EQ(m.sampleConeRatio(i, j), 1.0f);
            } else if (a == ConeAlgorithm::Corrected) {
                // The spike falls away in every direction: a neighbour's cone reaches it,
                // (1/32) / (1 - 0.5); a diagonal one sqrt(2) times further.
                EXPECT_NEAR(m.sampleConeRatio(17, 16), (1.0f / 32.0f) / 0.5f, 1e-6f);
                EXPECT_NEAR(m.sampleConeRatio(15, 15), std::sqrt(2.0f) / 32.0f / 0.5f, 1e-6f);
                EXPECT_NEAR(m.sampleConeRatio(16, 20), (4.0f / 32.0f) / 0.5f, 1e-6f);
            }
        }
    }
}

TEST(ReliefCones, PrunedSearchMatchesPlainAlgorithm) {
    // buildReliefMap prunes the search; referenceConeRatio runs thesis algorithm 2 as written.
    // Both take the minimum over the same sample tests, so they agree exactly. Sizes that are
    // not powers of two, non-square maps, and terraces (many equal heights: plateaus, where
    // "higher" and "falls away" are decided by ties) included.
    enum Kind { kNoise, kBumps, kTerraces };
    struct Case {
        int w, h;
        Kind kind;
        bool tiled;
    };
    for (const Case& c :
         {Case{37, 23, kNoise, false}, Case{37, 23, kNoise, true}, Case{70, 41, kBumps, false},
          Case{70, 41, kBumps, true}, Case{20, 66, kNoise, true}, Case{9, 9, kBumps, false},
          Case{33, 29, kTerraces, false}, Case{33, 29, kTerraces, true}}) {
        Image hf =
            c.kind == kNoise ? noiseField(c.w, c.h, unsigned(c.w)) : bumpField(c.w, c.h, 3, 9);
        if (c.kind == kTerraces)
            for (float& x : hf.data) x = std::round(x * 4.0f) / 4.0f;
        const ReliefMap m = buildReliefMap(hf, 0.1f, c.tiled);
        int mismatches = 0;
        for (int j = 0; j < c.h; ++j)
            for (int i = 0; i < c.w; ++i)
                mismatches += m.sampleConeRatio(i, j) !=
                              referenceConeRatio(hf, c.tiled, ConeAlgorithm::Corrected, i, j);
        EXPECT_EQ(mismatches, 0) << c.w << " x " << c.h << " kind " << c.kind << " tiled "
                                 << c.tiled;
    }
}

TEST(ReliefCones, OriginalRatiosFiniteAndAsReference) {
    const Image hf = noiseField(14, 11, 10);
    for (bool tiled : {false, true}) {
        const ReliefMap m = buildReliefMap(hf, 0.1f, tiled, ConeAlgorithm::Original);
        for (int j = 0; j < 11; ++j) {
            for (int i = 0; i < 14; ++i) {
                const float c = m.sampleConeRatio(i, j);
                EXPECT_GT(c, 0.0f);
                EXPECT_LE(c, 1.0f);
                EXPECT_EQ(c, referenceConeRatio(hf, tiled, ConeAlgorithm::Original, i, j));
            }
        }
    }
}

// Thesis fig. 3.4: algorithm 1 traces its rays from the top of the source column, so a feature
// whose far side falls away more gently than those rays descend never shows them an exit, and
// the cone is left wide open; a ray shallower than that far side, arriving lower down, passes
// through the feature's tip within one cone step. Here: a plateau at 0.3, a steep front up to
// a peak of 0.7, a far side falling 0.025 per sample, all constant along v; a ray at 5 degrees
// elevation (0.007 height units per sample at depth 0.1) towards the peak.
TEST(ReliefCones, OriginalAlgorithmSkipsWhatCorrectedFinds) {
    const int w = 128, h = 16, front = 70, peak = front + 2, far_samples = 28;
    const float depth = 0.1f;
    Image hf(w, h, 1);
    for (int j = 0; j < h; ++j) {
        for (int i = 0; i < w; ++i) {
            float x = 0.3f;
            if (i > front && i <= peak) x = 0.3f + 0.4f * float(i - front) / float(peak - front);
            if (i > peak) x = std::max(0.0f, 0.7f - 0.7f * float(i - peak) / float(far_samples));
            hf.at(i, j) = x;
        }
    }
    const ReliefMap original = buildReliefMap(hf, depth, false, ConeAlgorithm::Original);
    const ReliefMap corrected = buildReliefMap(hf, depth, false, ConeAlgorithm::Corrected);
    // In front of the peak algorithm 1 sees nothing, algorithm 2 the peak's tip.
    EXPECT_EQ(original.sampleConeRatio(front - 1, 8), 1.0f);
    EXPECT_LT(corrected.sampleConeRatio(front - 1, 8), 0.1f);

    const glm::vec3 entry(0.11f, 0.5f, depth), dir = rayDirection(5.0f, 0.0f);
    const auto linear = linearReference(corrected, entry, dir);
    ASSERT_TRUE(linear.has_value());
    const float hit_sample = linear->position.x * float(w - 1);
    EXPECT_GT(hit_sample, float(front));  // on the steep front of the peak
    EXPECT_LT(hit_sample, float(peak));
    const auto with_corrected = traceRelief(corrected, entry, dir, 200, 30);
    ASSERT_TRUE(with_corrected.has_value());
    // Same crossing, bisected 30 times by both (see compareRays).
    EXPECT_LT(glm::length(with_corrected->position - linear->position), 1e-4f);
    const auto with_original = traceRelief(original, entry, dir, 200, 30);
    // Algorithm 1's cones let the ray pass the peak: it misses, or lands beyond the peak.
    EXPECT_TRUE(!with_original || with_original->position.x * float(w - 1) > float(peak))
        << "algorithm 1 hit at sample " << with_original->position.x * float(w - 1);
}

// ---------------------------------------------------------------------------------------
// Ray stepping

TEST(ReliefTrace, ConeSteppingMatchesLinearSearchShallow) {
    expectConeMatchesLinear(5, 20, 11);
}

TEST(ReliefTrace, ConeSteppingMatchesLinearSearchSteep) {
    expectConeMatchesLinear(30, 90, 23);
}

TEST(ReliefTrace, FlatFieldHitIsAnalytic) {
    const float depth = 0.25f, level = 0.4f;
    const ReliefMap m = buildReliefMap(Image(16, 16, 1, level), depth, true);
    const glm::vec3 entry(0.3f, 0.6f, depth), dir = rayDirection(35.0f, 120.0f);
    const float t = depth * (1.0f - level) / -dir.z;  // where the ray reaches depth * level
    for (const auto& hit :
         {traceRelief(m, entry, dir, 64, 24), traceLinear(m, entry, dir, 64, 24)}) {
        ASSERT_TRUE(hit.has_value());
        // 24 halvings of a step shorter than the path (~0.3): < 2e-8, float rounding ~1e-7.
        EXPECT_NEAR(hit->t, t, 1e-6f);
        EXPECT_NEAR(hit->position.z, depth * level, 1e-6f);
    }
}

TEST(ReliefTrace, NonTiledRayLeavingTheSquareMisses) {
    const float depth = 0.1f;
    const ReliefMap m = buildReliefMap(Image(16, 16, 1, 0.2f), depth, false);
    // From u = 0.9 at 10 degrees the ray needs 0.08 / tan(10 deg) = 0.45 in u to reach the
    // surface: it leaves through the side u = 1 first.
    const glm::vec3 entry(0.9f, 0.5f, depth), dir = rayDirection(10.0f, 0.0f);
    EXPECT_FALSE(traceRelief(m, entry, dir, 64, 16).has_value());
    EXPECT_FALSE(traceLinear(m, entry, dir, 1000, 16).has_value());
    // The same ray on a tiled map wraps and hits at u = 1.35.
    const ReliefMap tiled = buildReliefMap(Image(16, 16, 1, 0.2f), depth, true);
    const auto hit = traceRelief(tiled, entry, dir, 64, 24);
    ASSERT_TRUE(hit.has_value());
    EXPECT_NEAR(hit->position.x, 0.9f + 0.08f / std::tan(radians(10.0f)), 1e-5f);
}

TEST(ReliefTrace, TiledHitsRepeatWithPeriodOne) {
    const ReliefMap m = buildReliefMap(bumpField(32, 32, 12, 8), 0.15f, true);
    std::mt19937 rng(13);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    for (int n = 0; n < 50; ++n) {
        const glm::vec3 entry(unit(rng), unit(rng), 0.15f);
        const glm::vec3 dir = rayDirection(10.0f + 70.0f * unit(rng), 360.0f * unit(rng));
        const auto a = traceRelief(m, entry, dir, 500, 24);
        const auto b = traceRelief(m, entry + glm::vec3(1.0f, -1.0f, 0.0f), dir, 500, 24);
        ASSERT_TRUE(a && b);  // a tiled surface covers every ray
        // The shifted entry rounds differently (~1 ulp of 2): the hit moves by < 1e-5.
        EXPECT_NEAR(b->position.x - 1.0f, a->position.x, 1e-5f);
        EXPECT_NEAR(b->position.y + 1.0f, a->position.y, 1e-5f);
        EXPECT_NEAR(b->position.z, a->position.z, 1e-5f);
    }
}

TEST(ReliefTrace, UpwardRaysMissAndBuriedEntriesHitAtOnce) {
    const ReliefMap m = buildReliefMap(Image(8, 8, 1, 0.5f), 0.1f, false);
    EXPECT_FALSE(traceRelief(m, {0.5f, 0.5f, 0.1f}, {1.0f, 0.0f, 0.0f}, 16, 8));
    EXPECT_FALSE(traceRelief(m, {0.5f, 0.5f, 0.1f}, {0.0f, 0.0f, 1.0f}, 16, 8));
    EXPECT_FALSE(traceLinear(m, {0.5f, 0.5f, 0.1f}, {0.0f, 1.0f, 0.0f}, 16, 8));
    const auto buried = traceRelief(m, {0.5f, 0.5f, 0.02f}, {0.0f, 0.0f, -1.0f}, 16, 8);
    ASSERT_TRUE(buried.has_value());
    EXPECT_EQ(buried->t, 0.0f);
    // Entering the side face u = 0 below the border height (0.05): a wall hit at the entry.
    const auto wall = traceRelief(m, {0.0f, 0.5f, 0.02f}, rayDirection(10.0f, 0.0f), 16, 8);
    ASSERT_TRUE(wall.has_value());
    EXPECT_EQ(wall->t, 0.0f);
    // All but level rays and denormal directions are misses, not overflowing steps.
    EXPECT_FALSE(traceRelief(m, {0.5f, 0.5f, 0.1f}, {1.0f, 0.0f, -1e-20f}, 16, 8));
    EXPECT_FALSE(traceRelief(m, {0.5f, 0.5f, 0.1f}, {0.0f, 0.0f, -1e-40f}, 16, 8));
    // Non-finite input is a miss, not a NaN hit.
    EXPECT_FALSE(traceRelief(m, {std::nanf(""), 0.5f, 0.1f}, {0.0f, 0.0f, -1.0f}, 16, 8));
    EXPECT_FALSE(traceLinear(m, {0.5f, 0.5f, 0.1f}, {std::nanf(""), 0.0f, -1.0f}, 16, 8));
}

// ---------------------------------------------------------------------------------------
// Bad input

TEST(ReliefErrors, BadInputThrowsError) {
    EXPECT_THROW(buildReliefMap(Image(8, 8, 2, 0.5f), 0.1f, false), Error);
    EXPECT_THROW(buildReliefMap(Image(1, 8, 1, 0.5f), 0.1f, false), Error);
    Image nan_image(8, 8, 1, 0.5f);
    nan_image.at(3, 4) = std::nanf("");
    EXPECT_THROW(buildReliefMap(nan_image, 0.1f, false), Error);
    Image high(8, 8, 1, 0.5f);
    high.at(1, 1) = 1.5f;
    try {
        buildReliefMap(high, 0.1f, false);
        ADD_FAILURE() << "no error for a height of 1.5";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("(1, 1)"), std::string::npos) << e.what();
    }
    EXPECT_THROW(buildReliefMap(Image(8, 8, 1, 0.5f), 0.0f, false), Error);
    EXPECT_THROW(buildReliefMap(Image(8, 8, 1, 0.5f), std::nanf(""), false), Error);
    EXPECT_THROW(referenceConeRatio(Image(8, 8, 1, 0.5f), false, ConeAlgorithm::Corrected, 8, 0),
                 Error);
}

}  // namespace btf
