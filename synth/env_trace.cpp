#include "synth/env_trace.h"

#include "core/error.h"
#include "core/lighting.h"
#include "core/log.h"
#include "core/math.h"
#include "core/projection.h"
#include "core/relief_map.h"
#include "core/shared_glsl.h"
#include "synth/mesh.h"
#include "synth/rng.h"
#include "synth/sampling.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <mutex>
#include <optional>

namespace btf {
namespace {

constexpr float kInfinity = std::numeric_limits<float>::infinity();
// Streams of the environment draws: pass kEnvironmentPass + k for draw pair k, beyond the
// tracer's bounce passes (1 + at most 65536 paths, synth/rng.h), so no stream is shared.
constexpr uint64_t kEnvironmentPass = uint64_t(1) << 20;

// A primary hit as the tracer shades it (synth/trace.cpp shadePoint): the relief map's
// normal on the height field, the face normal on walls, the lift straight up.
struct EnvPoint {
    glm::vec3 origin, ng, ns, wo;
    glm::vec4 td, ts;
    float height;
    bool occludable, wall;
};

class EnvTracer {
public:
    explicit EnvTracer(const Scene& s)
        : scene_(s), env_(*s.environment), mesh_(s.height, s.depth, s.tiled) {
        if (!mesh_.flat()) relief_ = buildReliefSurface(s.height, s.depth, s.tiled);
        ray_offset_ = glsl::rayLift(s.depth);
        origin_height_ = mesh_.maxHeight() + 1e-4f * (1.0f + s.depth);
        strata_rows_ = 1;
        for (int r = 1; r * r <= s.btf.spp; ++r)
            if (s.btf.spp % r == 0) strata_rows_ = r;
        strata_columns_ = s.btf.spp / strata_rows_;
        const bool lambert_only =
            s.diffuse_model == DiffuseModel::Lambert && s.specular_model == SpecularModel::None;
        closed_form_ = env_.uniform() && lambert_only && mesh_.flat();
    }

    Image render(const Direction& view, TraceStats* stats) const;

private:
    float pixel(int px, int py, const RectifyingProjection& proj, const glm::vec3& wo, uint64_t key,
                glm::vec3* out, TraceStats& c) const;
    EnvPoint shadePoint(const MeshHit& hit, const glm::vec3& wo) const;
    glm::vec3 reflectance(const EnvPoint& p, const glm::vec3& l) const {
        return glsl::diffuseReflectance(int(scene_.diffuse_model), p.ns, l, p.wo, p.td) +
               glsl::specularReflectance(int(scene_.specular_model), p.ns, l, p.wo, p.ts);
    }
    bool visible(const EnvPoint& p, const glm::vec3& l, TraceStats& c) const;
    glm::vec3 estimate(const EnvPoint& p, Rng& rng, TraceStats& c) const;

    const Scene& scene_;
    const Environment& env_;
    HeightFieldMesh mesh_;
    std::optional<ReliefMap> relief_;
    float ray_offset_, origin_height_;
    int strata_rows_, strata_columns_;
    bool closed_form_;
};

EnvPoint EnvTracer::shadePoint(const MeshHit& hit, const glm::vec3& wo) const {
    EnvPoint p;
    p.wall = hit.wall != WallFace::None;
    p.ng = hit.back_face ? -hit.normal : hit.normal;
    const bool surface = !p.wall && !hit.back_face;
    p.ns = surface && relief_ ? relief_->normalAt(hit.uv.x, hit.uv.y)
           : surface          ? glm::vec3(0.0f, 0.0f, 1.0f)
                              : p.ng;
    p.wo = wo;
    p.td = scene_.diffuse.rgbaAt(hit.uv.x, hit.uv.y, scene_.tiled);
    p.ts = scene_.specular.rgbaAt(hit.uv.x, hit.uv.y, scene_.tiled);
    p.height = hit.position.z;
    p.origin = surface ? hit.position + glm::vec3(0.0f, 0.0f, ray_offset_ / std::max(p.ng.z, 0.05f))
                       : hit.position + p.ng * ray_offset_;
    p.occludable = scene_.shadows && surface && !mesh_.flat();
    return p;
}

// synth/trace.cpp shadeLights' visibility: the light behind the facet's plane is blocked by
// the solid; nothing lies above the field's highest point.
bool EnvTracer::visible(const EnvPoint& p, const glm::vec3& l, TraceStats& c) const {
    if (!p.occludable) return true;
    if (glm::dot(p.ng, l) <= 0.0f) return false;
    if (p.height >= mesh_.maxHeight()) return true;
    ++c.shadow_rays;
    return !mesh_.occluded(p.origin, l, 0.0f, kInfinity);
}

// One-sample-per-technique MIS with the balance heuristic: each draw w contributes
// f(w) L(w) / (p_env(w) + p_brdf(w)), which is unbiased wherever either density is positive.
glm::vec3 EnvTracer::estimate(const EnvPoint& p, Rng& rng, TraceStats& c) const {
    const Frame frame = Frame::fromNormal(p.ns);
    const glm::vec3 wo_local = frame.toLocal(p.wo);
    const LobeMixture lobes(scene_.diffuse_model, scene_.specular_model, p.td, p.ts);
    glm::vec3 sum(0.0f);
    auto add = [&](const glm::vec3& w) {
        ++c.light_evaluations;
        if (w.z <= 0.0f || glm::dot(p.ns, w) <= 0.0f) return;  // ground, or unlit side
        const glm::vec3 l = env_.radiance(w);
        if (l == glm::vec3(0.0f)) return;
        const glm::vec3 f = reflectance(p, w);
        if (f == glm::vec3(0.0f) || !visible(p, w, c)) return;
        ++c.reflectance_evaluations;
        const float density = env_.pdf(w) + lobes.pdf(wo_local, frame.toLocal(w));
        if (density > 0.0f) sum += f * l / density;
    };
    glm::vec3 w;
    const glm::vec2 xi_env(rng.uniform(), rng.uniform());
    if (env_.sample(xi_env, &w) > 0.0f) add(w);
    const float xi_lobe = rng.uniform();
    const glm::vec2 xi(rng.uniform(), rng.uniform());
    glm::vec3 wi_local;
    if (lobes.reflects() && lobes.sample(wo_local, xi_lobe, xi, &wi_local))
        add(glm::normalize(frame.toWorld(wi_local)));
    return sum;
}

float EnvTracer::pixel(int px, int py, const RectifyingProjection& proj, const glm::vec3& wo,
                       uint64_t key, glm::vec3* out, TraceStats& c) const {
    const int r = scene_.btf.resolution, spp = scene_.btf.spp;
    const int pixel_index = py * r + px;
    glm::vec3 sum(0.0f);
    int hits = 0;
    for (int s = 0; s < spp; ++s) {
        // The tracer's sample positions (synth/trace.cpp samplePosition).
        float fx = 0.5f, fy = 0.5f;
        if (spp > 1) {
            Rng jitter(scene_.btf.seed, key, uint64_t(pixel_index), uint64_t(s),
                       uint64_t(RngPass::PixelJitter));
            fx = (float(s % strata_columns_) + jitter.uniform()) / float(strata_columns_);
            fy = (float(s / strata_columns_) + jitter.uniform()) / float(strata_rows_);
        }
        const glm::vec2 xy((float(px) + fx) / float(r), 1.0f - (float(py) + fy) / float(r));
        MeshHit hit;
        ++c.primary_rays;
        if (!mesh_.intersect(proj.unproject(xy, origin_height_), -wo, 0.0f, kInfinity, &hit))
            continue;
        ++hits;
        const EnvPoint p = shadePoint(hit, wo);
        sum += glm::max(glm::vec3(scene_.ambient.rgbaAt(hit.uv.x, hit.uv.y, scene_.tiled)),
                        glm::vec3(0.0f));
        if (closed_form_) {
            // Lambert: f = albedo / pi; a uniform sky fills the top's hemisphere (integral of
            // cos = pi) and half a wall's (the other half sees the ground): pi / 2.
            sum += glm::vec3(p.td) * env_.uniformValue() * (p.wall ? 0.5f : 1.0f);
            continue;
        }
        const int n = scene_.environment_samples;
        glm::vec3 estimate_sum(0.0f);
        for (int k = 0; k < n; ++k) {
            Rng rng(scene_.btf.seed, key, uint64_t(pixel_index), uint64_t(s),
                    kEnvironmentPass + uint64_t(k));
            estimate_sum += estimate(p, rng, c);
        }
        sum += estimate_sum / float(n);
    }
    c.hits += uint64_t(hits);
    *out = hits > 0 ? sum / float(hits) : glm::vec3(0.0f);
    return float(hits) / float(spp);
}

Image EnvTracer::render(const Direction& view, TraceStats* stats) const {
    Timer timer;
    const RectifyingProjection proj =
        viewProjection(view.theta, view.phi, scene_.depth, scene_.tiled);
    const glm::vec3 wo = glm::normalize(glm::vec3(proj.tx, proj.ty, 1.0f));
    uint32_t theta_bits, phi_bits;
    std::memcpy(&theta_bits, &view.theta, 4);
    std::memcpy(&phi_bits, &view.phi, 4);
    const uint64_t key = (uint64_t(theta_bits) << 32) | phi_bits;  // the tracer's view key
    const int r = scene_.btf.resolution;
    Image image(r, r, 4);
    std::mutex mutex;
    TraceStats total;
    tbb::parallel_for(tbb::blocked_range<int>(0, r), [&](const tbb::blocked_range<int>& rows) {
        TraceStats c;
        for (int py = rows.begin(); py != rows.end(); ++py)
            for (int px = 0; px < r; ++px) {
                glm::vec3 rgb;
                const float coverage = pixel(px, py, proj, wo, key, &rgb, c);
                float* t = image.texel(px, py);
                t[0] = rgb.x;
                t[1] = rgb.y;
                t[2] = rgb.z;
                t[3] = coverage;
            }
        const std::lock_guard<std::mutex> lock(mutex);
        total += c;
    });
    if (stats) {
        *stats += total;
        stats->trace_seconds += timer.seconds();
    }
    return image;
}

void requireEnvironment(const Scene& scene) {
    if (!scene.environment) throw Error("--image ...:env needs a scene with light.environment");
    if (scene.bounces > 0)
        throw Error(
            "--image ...:env simulates direct environment light only: set "
            "interreflection.bounces=0");
}

}  // namespace

Image renderEnvironmentImage(const Scene& scene, const Direction& view, TraceStats* stats) {
    requireEnvironment(scene);
    Timer timer;
    const EnvTracer tracer(scene);
    if (stats) stats->setup_seconds += timer.seconds();
    return tracer.render(view, stats);
}

Image renderDiscretizedEnvironmentImage(const Scene& scene, const Direction& view,
                                        TraceStats* stats) {
    requireEnvironment(scene);
    const DirectionIrradiance e = directionIrradiance(*scene.environment);
    Scene unit = scene;
    unit.light_intensity = 0.0f;
    const Tracer ambient_tracer(unit, stats);
    Image out = ambient_tracer.renderImage(view, direction(0), stats);  // Ta alone, and coverage
    const Image ambient = out;
    unit.light_intensity = 1.0f;
    const Tracer tracer(unit, stats);
    for (int i = 0; i < kDirectionCount; ++i) {
        const glm::vec3& ei = e[size_t(i)];
        if (ei == glm::vec3(0.0f)) continue;  // no light from this direction's share
        const Image lit = tracer.renderImage(view, direction(i), stats);
        for (size_t t = 0; t < out.texelCount(); ++t)
            for (int c = 0; c < 3; ++c)
                out.data[t * 4 + c] += ei[c] * (lit.data[t * 4 + c] - ambient.data[t * 4 + c]);
    }
    return out;
}

}  // namespace btf
