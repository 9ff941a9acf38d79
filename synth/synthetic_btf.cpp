#include "synth/synthetic_btf.h"

#include "core/directions.h"
#include "core/math.h"
#include "core/projection.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

namespace btf {

RawBtf syntheticLowRankBtf(int resolution, int rank, uint64_t seed, bool grayscale) {
    RawBtf raw(resolution);
    const size_t pixels = raw.pixelCount();
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<float> uniform(0.0f, 1.0f);
    // Spatial factors: smooth random waves, so the pyramid has content on every level.
    std::vector<float> a(size_t(rank) * pixels);
    for (int i = 0; i < rank; ++i) {
        const float fx = 1.0f + 7.0f * uniform(rng), fy = 1.0f + 7.0f * uniform(rng);
        const float px = 6.28f * uniform(rng), py = 6.28f * uniform(rng);
        for (int y = 0; y < resolution; ++y)
            for (int x = 0; x < resolution; ++x) {
                const float u = (float(x) + 0.5f) / float(resolution);
                const float v = (float(y) + 0.5f) / float(resolution);
                a[i * pixels + size_t(y) * resolution + x] =
                    std::sin(fx * 6.28f * u + px) * std::cos(fy * 6.28f * v + py) +
                    0.3f * (uniform(rng) - 0.5f);
            }
    }
    std::vector<float> b(size_t(rank) * kDirectionCount * kDirectionCount * 3);
    for (float& value : b) value = uniform(rng) - 0.3f;
    if (grayscale)
        for (size_t i = 0; i < b.size(); i += 3) b[i + 1] = b[i + 2] = b[i];
    std::fill(raw.mask.begin(), raw.mask.end(), 1.0f);
    tbb::parallel_for(0, kDirectionCount * kDirectionCount, [&](int image) {
        float* out = raw.image(image / kDirectionCount, image % kDirectionCount);
        for (size_t p = 0; p < pixels; ++p)
            for (int c = 0; c < 3; ++c) {
                float sum = 0.0f;
                for (int i = 0; i < rank; ++i)
                    sum += a[i * pixels + p] *
                           b[(size_t(i) * kDirectionCount * kDirectionCount + image) * 3 + c];
                out[p * 3 + c] = sum;
            }
    });
    return raw;
}

namespace {

struct Bumps {
    float phase[6];
    // Height in [0, 1] and its gradient.
    float height(float u, float v, float& du, float& dv) const {
        const float k1 = 2.0f * kPi * 3.0f, k2 = 2.0f * kPi * 4.0f, k3 = 2.0f * kPi * 7.0f;
        const float s1 = std::sin(k1 * u + phase[0]), c1 = std::cos(k1 * u + phase[0]);
        const float s2 = std::sin(k2 * v + phase[1]), c2 = std::cos(k2 * v + phase[1]);
        const float s3 = std::sin(k3 * (u + v) + phase[2]), c3 = std::cos(k3 * (u + v) + phase[2]);
        du = 0.35f * k1 * c1 * s2 + 0.1f * k3 * c3;
        dv = 0.35f * s1 * k2 * c2 + 0.1f * k3 * c3;
        return 0.5f + 0.35f * s1 * s2 + 0.1f * s3;
    }
};

// Per view: the surface point, normal, height and albedo each pixel shows.
struct Hit {
    glm::vec3 normal;
    glm::vec3 albedo;
    float height;
    float du, dv;
};

// Where each pixel of each view meets the bumps (the view's mask is written here).
std::vector<Hit> traceHits(RawBtf& raw, const Bumps& bumps, float depth, bool grayscale) {
    const int r = raw.resolution;
    const size_t pixels = raw.pixelCount();
    std::vector<Hit> hits(size_t(kDirectionCount) * pixels);
    tbb::parallel_for(0, kDirectionCount, [&](int view) {
        const Direction dir = direction(view);
        const RectifyingProjection proj = rectifyingProjection(dir.theta, dir.phi, depth);
        float* mask = raw.viewMask(view);
        for (int y = 0; y < r; ++y)
            for (int x = 0; x < r; ++x) {
                const glm::vec2 xy((float(x) + 0.5f) / float(r),
                                   1.0f - (float(y) + 0.5f) / float(r));
                // Fixed-point steps toward the height the view ray meets, from the top.
                float h = depth;
                glm::vec3 uvh = proj.unproject(xy, h);
                float du = 0, dv = 0, height = 1.0f;
                for (int step = 0; step < 4; ++step) {
                    height = bumps.height(uvh.x, uvh.y, du, dv);
                    h = 0.5f * h + 0.5f * depth * height;  // damped: steep views overshoot
                    uvh = proj.unproject(xy, h);
                }
                const size_t p = size_t(y) * r + x;
                Hit& hit = hits[size_t(view) * pixels + p];
                const bool inside =
                    uvh.x >= 0.0f && uvh.x <= 1.0f && uvh.y >= 0.0f && uvh.y <= 1.0f;
                mask[p] = inside ? 1.0f : 0.0f;
                hit.normal = glm::normalize(glm::vec3(-depth * du, -depth * dv, 1.0f));
                hit.height = height;
                hit.du = du;
                hit.dv = dv;
                const float stone = std::clamp((height - 0.45f) * 8.0f, 0.0f, 1.0f);
                hit.albedo = grayscale ? glm::vec3(0.2f + 0.6f * stone)
                                       : glm::mix(glm::vec3(0.15f, 0.45f, 0.1f),
                                                  glm::vec3(0.7f, 0.25f, 0.15f), stone);
            }
    });

    return hits;
}

// The images: each view's hits lit from every light.
void shadeHits(RawBtf& raw, const std::vector<Hit>& hits, float depth) {
    const size_t pixels = raw.pixelCount();
    tbb::parallel_for(0, kDirectionCount * kDirectionCount, [&](int image) {
        const int view = image / kDirectionCount, light = image % kDirectionCount;
        const glm::vec3 l = direction(light).vector();
        const glm::vec3 v = direction(view).vector();
        const glm::vec3 h = glm::normalize(l + v);
        const float tan_l = std::tan(direction(light).theta);
        const float* mask = raw.viewMask(view);
        float* out = raw.image(view, light);
        for (size_t p = 0; p < pixels; ++p) {
            if (mask[p] == 0.0f) continue;  // empty pixels stay black
            const Hit& hit = hits[size_t(view) * pixels + p];
            // Soft self-shadowing: low points lit from low angles, slopes facing away.
            const float rise = hit.du * l.x + hit.dv * l.y;
            const float shadow = std::clamp(
                1.0f - depth * tan_l * (1.0f - hit.height) * 2.0f - 0.05f * rise * depth * tan_l,
                0.0f, 1.0f);
            const float n_dot_l = std::max(glm::dot(hit.normal, l), 0.0f);
            const float n_dot_h = std::max(glm::dot(hit.normal, h), 0.0f);
            const float spec = 0.3f * std::pow(n_dot_h, 40.0f);
            for (int c = 0; c < 3; ++c)
                out[p * 3 + c] =
                    0.02f + shadow * (hit.albedo[c] * kInvPi * n_dot_l + spec * n_dot_l);
        }
    });
}

}  // namespace

RawBtf syntheticSurfaceBtf(int resolution, float depth, uint64_t seed, bool grayscale) {
    RawBtf raw(resolution);
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<float> uniform(0.0f, 6.28f);
    Bumps bumps{};
    for (float& p : bumps.phase) p = uniform(rng);
    const std::vector<Hit> hits = traceHits(raw, bumps, depth, grayscale);
    shadeHits(raw, hits, depth);
    return raw;
}

}  // namespace btf
