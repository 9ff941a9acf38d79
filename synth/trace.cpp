#include "synth/trace.h"

#include "core/error.h"
#include "core/lighting.h"
#include "core/lighting_lanes.h"
#include "core/limits.h"
#include "core/log.h"
#include "core/math.h"
#include "core/projection.h"
#include "core/relief_map.h"
#include "core/shared_glsl.h"
#include "synth/horizon.h"
#include "synth/rng.h"
#include "synth/sampling.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cassert>
#include <cmath>
#include <cstring>
#include <limits>
#include <mutex>
#include <optional>
#include <string>

namespace btf {
namespace {

constexpr float kInfinity = std::numeric_limits<float>::infinity();

// Per-task counts are a TraceStats (its counters only), summed across threads under a lock
// (integer sums: the totals do not depend on order).
using Counters = TraceStats;

struct SharedCounters {
    std::mutex mutex;
    TraceStats total;
    void add(const Counters& c) {
        const std::lock_guard<std::mutex> lock(mutex);
        total += c;
    }
    void addTo(TraceStats* stats) const {
        if (stats) *stats += total;
    }
};

// One texture slot: sampled per hit, or once when constant.
class Slot {
public:
    Slot(const Texture& texture, bool tiled, const char* name) : texture_(texture), tiled_(tiled) {
        const int c = texture.image.channels;
        if (texture.image.empty() || c < 1 || c > 16)
            throw Error(std::string("scene: the ") + name + " texture is empty or has " +
                        std::to_string(c) + " channels");
        if (texture.isConstant()) constant_ = Texture::rgba(texture.image.data.data(), c);
    }
    glm::vec4 at(const glm::vec2& uv) const {
        return constant_ ? *constant_ : texture_.rgbaAt(uv.x, uv.y, tiled_);
    }

private:
    Texture texture_;
    bool tiled_;
    std::optional<glm::vec4> constant_;
};

// What a hit needs for shading toward any light and for continuing a path.
struct ShadePoint {
    glm::vec3 origin;  // spawn point of shadow and bounce rays: the hit, lifted off its plane
    glm::vec3 ng;      // geometric normal (out of the solid, toward the ray's side)
    glm::vec3 ns;      // shading normal
    glm::vec3 wo;      // toward the previous path vertex (the viewer for primary hits)
    glm::vec4 td, ts;
    float height;     // volume height of the hit
    bool occludable;  // a shadow ray from here can meet something
    bool can_bounce;  // a bounce ray from here can meet something
};

// A set of lights: bit i % 64 of word i / 64 for light i.
struct LightBits {
    static constexpr int kWords = (kMaxDirections + 63) / 64;
    std::array<uint64_t, kWords> w{};

    void set(int i) { w[size_t(i >> 6)] |= uint64_t(1) << (i & 63); }
    bool intersects(const LightBits& o) const {
        uint64_t any = 0;
        for (int k = 0; k < kWords; ++k) any |= w[size_t(k)] & o.w[size_t(k)];
        return any != 0;
    }
    // f(i) for every light of the set, the highest index first.
    template <typename F>
    void forEachDescending(F&& f) const {
        for (int k = kWords - 1; k >= 0; --k)
            for (uint64_t x = w[size_t(k)]; x != 0;) {
                const int bit = 63 - __builtin_clzll(x);
                x &= ~(uint64_t(1) << bit);
                f(64 * k + bit);
            }
    }
};

// The set's light directions as arrays of components, padded with zero vectors (which face
// nothing) to whole groups of 4 for the facing tests.
struct LightArrays {
    static constexpr int kCapacity = (kMaxDirections + 3) / 4 * 4;
    int count = 0;
    alignas(16) float x[kCapacity] = {}, y[kCapacity] = {}, z[kCapacity] = {};

    LightArrays(const glm::vec3* lights, int n) : count(n) {
        for (int i = 0; i < n; ++i) {
            x[i] = lights[i].x;
            y[i] = lights[i].y;
            z[i] = lights[i].z;
        }
    }
};

// The view's rays: orthographic along -wo through the rectified image (thesis eq. 3.9).
struct ViewSetup {
    RectifyingProjection projection;
    glm::vec3 down;  // primary ray direction
    glm::vec3 wo;    // toward the viewer
    uint64_t key;    // RNG key of the view
    // Decides shadow tests toward the lights passed without a ray where it can; nullptr:
    // a ray for every test.
    const HorizonBounds* horizon = nullptr;
    bool near_walk = true;  // HorizonBounds::test's
    // The lights shadeLights is given, as arrays; nullptr: it reads the vectors one by one.
    const LightArrays* light_arrays = nullptr;
};

}  // namespace

struct Tracer::Impl {
    int resolution, spp, bounces, bounce_samples;
    uint64_t seed;
    bool shadows, tiled;
    float e0, depth;
    DiffuseModel diffuse_model;
    SpecularModel specular_model;
    DirectionSet directions;  // the views' and lights' set (btf.directions)
    HeightFieldMesh mesh;
    std::optional<ReliefMap> relief;  // none on a flat field: every normal is +z there
    // For the lights of the set, where shadow rays can meet something.
    std::optional<HorizonBounds> horizon;
    // Per light of the set, the lights below it in its shared azimuth (same direction, lower
    // or equal slope, higher index: HorizonBounds::sharedAzimuth), with the horizon.
    std::vector<LightBits> shared_below;
    Slot ambient, diffuse, specular;
    float ray_offset;                 // lift of secondary ray origins off the hit's plane
    float origin_height;              // primary rays start just above the highest point
    int strata_columns, strata_rows;  // spp = columns x rows jittered strata per pixel
    bool reflects_light;              // E0 > 0 and some diffuse or specular model

    using PixelFn = float (*)(const Impl&, const ViewSetup&, int, int, const glm::vec3*, int,
                              glm::vec3*, Counters&, std::vector<RecordedRay>*);
    PixelFn render_pixel;

    Impl(const Scene& s, const ReliefMap* relief_map);
    ViewSetup viewSetup(const Direction& view) const;
    ShadePoint shadePoint(const MeshHit& hit, const glm::vec3& wo) const;
    glm::vec2 samplePosition(const ViewSetup& view, int pixel, int sample) const;
};

namespace {

// The diffuse + specular reflectance of a shading point for its lights: the models' view
// parts (shaders/lighting.glsl, OrenNayarView and CookTorranceView) are computed once for
// all of them, and their light parts take one light or lanes of several
// (core/lighting_lanes.h); either gives the one-call models' values bit for bit.
template <int kDiffuse, int kSpecular>
class PointLighting {
public:
    explicit PointLighting(const ShadePoint& p) : p_(p) {
        if constexpr (kDiffuse == DIFFUSE_OREN_NAYAR)
            diffuse_ = glsl::orenNayarView(p.ns, p.wo, p.td);
        if constexpr (kSpecular == SPECULAR_COOK_TORRANCE)
            specular_ = glsl::cookTorranceView(p.ns, p.wo, p.ts);
    }

    glm::vec3 operator()(const glm::vec3& l) const {
        glm::vec3 r(0.0f);
        if constexpr (kDiffuse == DIFFUSE_OREN_NAYAR)
            r += glsl::orenNayarLight(diffuse_, p_.ns, l);
        else if constexpr (kDiffuse != DIFFUSE_NONE)
            r += glsl::diffuseReflectance(kDiffuse, p_.ns, l, p_.wo, p_.td);
        if constexpr (kSpecular == SPECULAR_COOK_TORRANCE)
            r += glsl::cookTorranceLight(specular_, p_.ns, l, p_.wo);
        else if constexpr (kSpecular != SPECULAR_NONE)
            r += glsl::specularReflectance(kSpecular, p_.ns, l, p_.wo, p_.ts);
        return r;
    }

    // The same for glsl::lanes::kLightLanes lights, lane by lane.
    glsl::lanes::lvec3 operator()(const glsl::lanes::lvec3& l) const {
        namespace lanes = glsl::lanes;
        lanes::lvec3 r(0.0f);
        if constexpr (kDiffuse == DIFFUSE_OREN_NAYAR)
            r = r + lanes::orenNayarLight(diffuse_, p_.ns, l);
        else if constexpr (kDiffuse == DIFFUSE_LAMBERT)
            r = r + lanes::lambertReflectance(p_.ns, l, p_.td);
        if constexpr (kSpecular == SPECULAR_COOK_TORRANCE)
            r = r + lanes::cookTorranceLight(specular_, p_.ns, l, p_.wo);
        else if constexpr (kSpecular == SPECULAR_BLINN_PHONG)
            r = r + lanes::blinnPhongReflectance(p_.ns, l, p_.wo, p_.ts);
        return r;
    }

private:
    const ShadePoint& p_;
    glsl::OrenNayarView diffuse_{};
    glsl::CookTorranceView specular_{};
};

// One light's reflectance (a path vertex's sampled direction).
template <int kDiffuse, int kSpecular>
glm::vec3 reflectance(const ShadePoint& p, const glm::vec3& l) {
    return PointLighting<kDiffuse, kSpecular>(p)(l);
}

// The shadow test of light i (direction l) from p, which the horizon's table left undecided
// (or from a point without one): the walk decides what a ray would report (synth/horizon.h),
// a decision in view by it or the table passes on to the higher lights of its azimuth
// (by_margin: the lights so decided so far, the lower ones first), else a ray decides.
bool inView(const Tracer::Impl& im, const ShadePoint& p, const HorizonBounds* horizon,
            bool near_walk, const uint8_t* horizon_record, LightBits& by_margin, int i,
            const glm::vec3& l, Counters& c, std::vector<RecordedRay>* record) {
    if (horizon && by_margin.intersects(im.shared_below[size_t(i)])) {
        ++c.horizon_decisions;
        return true;
    }
    float tnear = 0.0f;  // where the walk left it, the stretch it found clear
    const HorizonBounds::Shadow shadow =
        horizon ? horizon->test(horizon_record, p.origin, i, near_walk, &tnear)
                : HorizonBounds::Shadow::Undecided;
    if (shadow != HorizonBounds::Shadow::Undecided) {
        ++c.horizon_decisions;
        if (shadow == HorizonBounds::Shadow::InView) by_margin.set(i);
        return shadow == HorizonBounds::Shadow::InView;
    }
    ++c.shadow_rays;
    return !im.mesh.occluded(p.origin, l, tnear, kInfinity, record);
}

// The lights toward which every reflectance has a factor above 0: n_s . l > 0 (every model
// carries max(n.l, 0)) and, where the solid can block, n_g . l > 0 (a light behind the
// triangle's own plane). glm::dot's sums, lane by lane.
LightBits facingLights(const ShadePoint& p, const glm::vec3* lights, int count,
                       const LightArrays* arrays) {
    LightBits facing;
    if (!arrays) {
        for (int i = 0; i < count; ++i)
            if (!(glm::dot(p.ns, lights[i]) <= 0.0f) &&
                !(p.occludable && glm::dot(p.ng, lights[i]) <= 0.0f))
                facing.set(i);
        return facing;
    }
    typedef float V4 __attribute__((vector_size(16)));
    typedef int32_t M4 __attribute__((vector_size(16)));
    const auto load = [](const float* a) {
        V4 v;
        std::memcpy(&v, a, sizeof v);
        return v;
    };
    const auto splat = [](float s) { return V4{s, s, s, s}; };
    const V4 sx = splat(p.ns.x), sy = splat(p.ns.y), sz = splat(p.ns.z);
    const V4 gx = splat(p.ng.x), gy = splat(p.ng.y), gz = splat(p.ng.z);
    const M4 occludable = M4{} - int32_t(p.occludable);
    for (int i = 0; i < count; i += 4) {
        const V4 x = load(arrays->x + i), y = load(arrays->y + i), z = load(arrays->z + i);
        const M4 away = ((sx * x + sy * y) + sz * z <= V4{}) |
                        (occludable & ((gx * x + gy * y) + gz * z <= V4{}));
        unsigned bits = 0;
        for (int k = 0; k < 4; ++k) bits |= unsigned(away[k] == 0) << k;
        facing.w[size_t(i >> 6)] |= uint64_t(bits) << (i & 63);
    }
    // The padding's lanes face nothing; a count short of the group's end clears the rest.
    if (count % 64 != 0) facing.w[size_t(count >> 6)] &= (uint64_t(1) << (count & 63)) - 1;
    return facing;
}

// Adds weight * E0-scaled direct light from every light to acc (next-event estimation at
// path vertices uses the same code with the path throughput as weight).
template <int kDiffuse, int kSpecular>
void shadeLights(const Tracer::Impl& im, const ShadePoint& p, const glm::vec3& weight,
                 const glm::vec3* lights, int light_count, const ViewSetup& view, glm::vec3* acc,
                 Counters& c, std::vector<RecordedRay>* record) {
    if constexpr (kDiffuse == DIFFUSE_NONE && kSpecular == SPECULAR_NONE) return;
    c.light_evaluations += uint64_t(light_count);
    // Nothing lies above the highest point of the field, so no shadow ray can meet anything.
    const bool trace_shadows = p.occludable && p.height < im.mesh.maxHeight();
    const HorizonBounds* const horizon = trace_shadows ? view.horizon : nullptr;
    const uint8_t* horizon_record = horizon ? horizon->record(p.origin) : nullptr;
    const PointLighting<kDiffuse, kSpecular> lighting(p);
    const LightBits facing = facingLights(p, lights, light_count, view.light_arrays);
    // The lights that reach the point: the table's decisions for its cell, then the rest one
    // by one, the set's lights being theta-major and the lower lights first, so that one
    // found in view by the margin decides the higher ones of its azimuth.
    LightBits lit = facing;
    if (trace_shadows) {
        LightBits by_margin, open = facing;
        if (horizon_record) {
            LightBits in_view, occluded;
            horizon->tableDecisions(horizon_record, in_view.w.data(), occluded.w.data(),
                                    LightBits::kWords);
            int decided = 0;
            for (int k = 0; k < LightBits::kWords; ++k) {
                const size_t w = size_t(k);
                by_margin.w[w] = facing.w[w] & in_view.w[w];
                open.w[w] = facing.w[w] & ~(in_view.w[w] | occluded.w[w]);
                decided += __builtin_popcountll(facing.w[w] & (in_view.w[w] | occluded.w[w]));
            }
            c.horizon_decisions += uint64_t(decided);
            lit = by_margin;
        } else {
            lit = LightBits{};
        }
        open.forEachDescending([&](int i) {
            if (inView(im, p, horizon, view.near_walk, horizon_record, by_margin, i, lights[i], c,
                       record))
                lit.set(i);
        });
    }
    std::array<int, kMaxDirections> lit_lights;
    int lit_count = 0;
    lit.forEachDescending([&](int i) { lit_lights[size_t(lit_count++)] = i; });
    c.reflectance_evaluations += uint64_t(lit_count);
    constexpr int kLanes = glsl::lanes::kLightLanes;
    for (int first = 0; first < lit_count; first += kLanes) {
        const int count = std::min(kLanes, lit_count - first);
        glsl::lanes::lvec3 l;
        for (int k = 0; k < kLanes; ++k) {
            // A short last group repeats its last light; those lanes are not used.
            const glm::vec3& d = lights[lit_lights[size_t(first + std::min(k, count - 1))]];
            l.x.v[k] = d.x;
            l.y.v[k] = d.y;
            l.z.v[k] = d.z;
        }
        const glsl::lanes::lvec3 r = lighting(l);
        for (int k = 0; k < count; ++k) acc[lit_lights[size_t(first + k)]] += weight * r[k];
    }
}

template <int kDiffuse, int kSpecular>
float renderPixel(const Tracer::Impl& im, const ViewSetup& view, int px, int py,
                  const glm::vec3* lights, int light_count, glm::vec3* out, Counters& c,
                  std::vector<RecordedRay>* record) {
    const int pixel = py * im.resolution + px;
    std::fill(out, out + light_count, glm::vec3(0.0f));
    glm::vec3 ambient(0.0f);
    int hits = 0;
    const glm::vec3 e0(im.e0);
    for (int s = 0; s < im.spp; ++s) {
        const glm::vec2 xy = im.samplePosition(view, pixel, s);
        const glm::vec3 origin = view.projection.unproject(xy, im.origin_height);
        MeshHit hit;
        ++c.primary_rays;
        if (!im.mesh.intersect(origin, view.down, 0.0f, kInfinity, &hit, record)) continue;
        ++hits;
        const ShadePoint p = im.shadePoint(hit, view.wo);
        // Ta at the primary hit only (see trace.h); shade()'s clamp to >= 0.
        ambient += glm::max(glm::vec3(im.ambient.at(hit.uv)), glm::vec3(0.0f));
        if (!im.reflects_light) continue;  // E0 = 0 or no model: ambient only
        shadeLights<kDiffuse, kSpecular>(im, p, e0, lights, light_count, view, out, c, record);
        if (!p.can_bounce) continue;

        // Interreflection paths from this hit, shared by all lights.
        for (int j = 0; j < im.bounce_samples; ++j) {
            Rng rng(im.seed, view.key, uint64_t(pixel), uint64_t(s),
                    uint64_t(RngPass::BouncePath) + uint64_t(j));
            ShadePoint x = p;
            glm::vec3 beta = e0 / float(im.bounce_samples);
            for (int b = 0; b < im.bounces; ++b) {
                const Frame frame = Frame::fromNormal(x.ns);
                const glm::vec3 wo_local = frame.toLocal(x.wo);
                const LobeMixture lobes(im.diffuse_model, im.specular_model, x.td, x.ts);
                const float xi_lobe = rng.uniform();
                const glm::vec2 xi(rng.uniform(), rng.uniform());
                glm::vec3 wi_local;
                if (!lobes.sample(wo_local, xi_lobe, xi, &wi_local)) break;
                const float pdf = lobes.pdf(wo_local, wi_local);
                // pdf > 0 for every accepted draw; the test guards float underflow of a lobe
                // far narrower than any sampled direction's distance from its peak
                if (!(pdf > 0.0f)) break;
                const glm::vec3 wi = glm::normalize(frame.toWorld(wi_local));
                // Leaves below the triangle's plane: the path enters the solid.
                if (glm::dot(wi, x.ng) <= 0.0f) break;
                beta *= reflectance<kDiffuse, kSpecular>(x, wi) / pdf;
                if (!(beta.x > 0.0f || beta.y > 0.0f || beta.z > 0.0f)) break;
                ++c.bounce_rays;
                MeshHit next;
                if (!im.mesh.intersect(x.origin, wi, 0.0f, kInfinity, &next, record)) break;
                if (next.back_face) break;  // only through rounding at a crease: absorbed
                x = im.shadePoint(next, -wi);
                shadeLights<kDiffuse, kSpecular>(im, x, beta, lights, light_count, view, out, c,
                                                 record);
                if (!x.can_bounce) break;
            }
        }
    }
    c.hits += uint64_t(hits);
    if (hits == 0) return 0.0f;
    const float inv = 1.0f / float(hits);
    for (int i = 0; i < light_count; ++i) out[i] = (ambient + out[i]) * inv;
    return float(hits) / float(im.spp);
}

template <int kDiffuse>
Tracer::Impl::PixelFn pickSpecular(SpecularModel model) {
    switch (model) {
        case SpecularModel::BlinnPhong:
            return &renderPixel<kDiffuse, SPECULAR_BLINN_PHONG>;
        case SpecularModel::CookTorrance:
            return &renderPixel<kDiffuse, SPECULAR_COOK_TORRANCE>;
        default:
            return &renderPixel<kDiffuse, SPECULAR_NONE>;
    }
}

Tracer::Impl::PixelFn pickPixelFunction(DiffuseModel diffuse, SpecularModel specular) {
    switch (diffuse) {
        case DiffuseModel::Lambert:
            return pickSpecular<DIFFUSE_LAMBERT>(specular);
        case DiffuseModel::OrenNayar:
            return pickSpecular<DIFFUSE_OREN_NAYAR>(specular);
        default:
            return pickSpecular<DIFFUSE_NONE>(specular);
    }
}

// Largest divisor of n not above sqrt(n): the strata grid closest to square.
int strataRows(int n) {
    int best = 1;
    for (int r = 1; r * r <= n; ++r)
        if (n % r == 0) best = r;
    return best;
}

}  // namespace

Tracer::Impl::Impl(const Scene& s, const ReliefMap* relief_map)
    : resolution(s.btf.resolution),
      spp(s.btf.spp),
      bounces(s.bounces),
      bounce_samples(s.bounce_samples),
      seed(s.btf.seed),
      shadows(s.shadows),
      tiled(s.tiled),
      e0(std::max(s.light_intensity, 0.0f)),
      depth(s.depth),
      diffuse_model(s.diffuse_model),
      specular_model(s.specular_model),
      directions(s.btf.directions),
      mesh(s.height, s.depth, s.tiled),
      ambient(s.ambient, s.tiled, "ambient"),
      diffuse(s.diffuse, s.tiled, "diffuse"),
      specular(s.specular, s.tiled, "specular") {
    // Within core/limits.h: the scene reader checks them.
    // btf-check traces images of any side (its --size x sqrt(--spp)), not only BTF resolutions.
    assert(kImageSide.admits(resolution) && kSpp.admits(spp));
    assert(kBounces.admits(bounces) && kBounceSamples.admits(bounce_samples));
    // Checked, not asserted: tests and bench hand-build Scenes, and the loader admits
    // intensities up to 1e300, which overflow to inf as floats.
    if (!std::isfinite(s.light_intensity)) throw Error("light.intensity must be finite");
    if (!mesh.flat() && (s.height.width < 2 || s.height.height < 2))
        throw Error("height map of " + std::to_string(s.height.width) + " x " +
                    std::to_string(s.height.height) +
                    " samples: shading normals need at least 2 x 2");
    if (relief_map) {
        if (relief_map->width != s.height.width || relief_map->height != s.height.height ||
            relief_map->tiled != s.tiled || relief_map->depth != s.depth)
            throw Error("Tracer: the relief map given does not belong to the scene's height map");
        if (!mesh.flat()) relief = *relief_map;
    } else if (!mesh.flat()) {
        // A flat field's normals are all +z (its slopes are 0): no map needed; that also
        // covers depth 0, which buildReliefMap refuses.
        relief = buildReliefSurface(s.height, s.depth, s.tiled);
    }
    ray_offset = glsl::rayLift(depth);  // the shaders' shadow-ray lift
    origin_height = mesh.maxHeight() + 1e-4f * (1.0f + depth);
    strata_rows = strataRows(spp);
    strata_columns = spp / strata_rows;
    render_pixel = pickPixelFunction(diffuse_model, specular_model);
    reflects_light =
        e0 > 0.0f && (diffuse_model != DiffuseModel::None || specular_model != SpecularModel::None);
    if (shadows && reflects_light && !mesh.flat()) {
        std::vector<glm::vec3> lights;
        for (const Direction& d : directions.directions()) lights.push_back(d.vector());
        horizon.emplace(mesh, lights.data(), int(lights.size()), ray_offset);
        shared_below.resize(lights.size());
        for (int i = 0; i < int(lights.size()); ++i)
            for (int j = i + 1; j < int(lights.size()); ++j)
                if (horizon->sharedAzimuth(i) >= 0 &&
                    horizon->sharedAzimuth(j) == horizon->sharedAzimuth(i) &&
                    horizon->slope(j) <= horizon->slope(i))
                    shared_below[size_t(i)].set(j);
    }
}

ViewSetup Tracer::Impl::viewSetup(const Direction& view) const {
    ViewSetup v;
    // A tiled surface's image is one period of it (core/projection.h tiledProjection).
    v.projection = viewProjection(view.theta, view.phi, depth, tiled);
    // The line of points with one image position: (u, v) - (tx, ty) h constant, so the view
    // direction is (tx, ty, 1) normalized (this keeps the projection's grazing clamp).
    v.wo = glm::normalize(glm::vec3(v.projection.tx, v.projection.ty, 1.0f));
    v.down = -v.wo;
    uint32_t theta_bits, phi_bits;
    std::memcpy(&theta_bits, &view.theta, 4);
    std::memcpy(&phi_bits, &view.phi, 4);
    v.key = (uint64_t(theta_bits) << 32) | phi_bits;
    return v;
}

glm::vec2 Tracer::Impl::samplePosition(const ViewSetup& view, int pixel, int sample) const {
    const int px = pixel % resolution, py = pixel / resolution;
    float fx = 0.5f, fy = 0.5f;  // one sample: the pixel centre, as the GL renderers take it
    if (spp > 1) {
        Rng rng(seed, view.key, uint64_t(pixel), uint64_t(sample), uint64_t(RngPass::PixelJitter));
        const int sx = sample % strata_columns, sy = sample / strata_columns;
        fx = (float(sx) + rng.uniform()) / float(strata_columns);
        fy = (float(sy) + rng.uniform()) / float(strata_rows);
    }
    // Image x follows u; row 0 is the top (y = 1) row.
    return {(float(px) + fx) / float(resolution), 1.0f - (float(py) + fy) / float(resolution)};
}

ShadePoint Tracer::Impl::shadePoint(const MeshHit& hit, const glm::vec3& wo) const {
    ShadePoint p;
    const bool wall = hit.wall != WallFace::None;
    p.ng = hit.back_face ? -hit.normal : hit.normal;
    if (wall || hit.back_face) {
        p.ns = p.ng;
    } else {
        // The relief map's normal: the GL relief renderer reconstructs exactly this one.
        p.ns = relief ? relief->normalAt(hit.uv.x, hit.uv.y) : glm::vec3(0.0f, 0.0f, 1.0f);
    }
    p.wo = wo;
    p.td = diffuse.at(hit.uv);
    p.ts = specular.at(hit.uv);
    p.height = hit.position.z;
    // Walls face away from the block: toward any light in front of them lies open space.
    const bool surface = !wall && !hit.back_face;
    if (surface) {
        // Lift height-field hits straight up, as the GL relief renderer does: a point above
        // the surface at its own (u, v) is above every triangle of a height field, whereas a
        // lift along the hit triangle's normal can land inside a neighbour at a concave
        // vertex (seen as shadows under a light straight overhead). Dividing by n_g.z keeps
        // the distance to the hit's own plane at ray_offset; the 0.05 floor bounds the lift
        // on cliff faces (20 x ray_offset).
        p.origin = hit.position + glm::vec3(0.0f, 0.0f, ray_offset / std::max(p.ng.z, 0.05f));
    } else {
        p.origin = hit.position + p.ng * ray_offset;
    }
    p.occludable = shadows && surface && !mesh.flat();
    p.can_bounce = bounces > 0 && surface && !mesh.flat();
    return p;
}

Tracer::Tracer(const Scene& scene, TraceStats* stats, const ReliefMap* relief) {
    Timer timer;
    impl_ = std::make_unique<Impl>(scene, relief);
    if (stats) stats->setup_seconds += timer.seconds();
}

Tracer::~Tracer() = default;

const HeightFieldMesh& Tracer::mesh() const {
    return impl_->mesh;
}

namespace {

// The views to trace: all when none are named.
std::vector<int> requestedViews(const std::vector<int>& named, int count) {
    std::vector<int> views = named;
    if (views.empty())
        for (int i = 0; i < count; ++i) views.push_back(i);
    for (int v : views)
        if (v < 0 || v >= count) throw Error("view index " + std::to_string(v) + " out of range");
    return views;
}

}  // namespace

RawBtf Tracer::traceBtf(const TraceOptions& options, TraceStats* stats) const {
    const Impl& im = *impl_;
    Timer timer;
    const int lights_count = im.directions.count();
    const std::vector<int> views = requestedViews(options.views, lights_count);
    const int r = im.resolution;
    RawBtf raw(r, im.directions);
    std::vector<glm::vec3> lights;
    for (const Direction& d : im.directions.directions()) lights.push_back(d.vector());
    const LightArrays light_arrays(lights.data(), lights_count);

    // Tasks of about 256 pixels: (view, block of rows).
    const int rows_per_task = std::clamp(256 / r, 1, r);
    const int tasks_per_view = (r + rows_per_task - 1) / rows_per_task;
    std::vector<std::atomic<int>> remaining(views.size());
    for (auto& n : remaining) n.store(tasks_per_view);
    std::optional<Progress> progress;
    if (options.progress) progress.emplace("trace", views.size());
    SharedCounters counters;

    tbb::parallel_for(
        tbb::blocked_range<size_t>(0, views.size() * size_t(tasks_per_view), 1),
        [&](const tbb::blocked_range<size_t>& range) {
            std::vector<RecordedRay>* record = options.record ? &options.record->local() : nullptr;
            Counters c;
            std::array<glm::vec3, kMaxDirections> out;
            for (size_t task = range.begin(); task != range.end(); ++task) {
                const size_t vi = task / size_t(tasks_per_view);
                const int view = views[vi];
                const int row0 = int(task % size_t(tasks_per_view)) * rows_per_task;
                ViewSetup setup = im.viewSetup(im.directions.direction(view));
                if (options.horizon && im.horizon &&
                    (im.horizon->hasTable() || options.horizon_walk))
                    setup.horizon = &*im.horizon;
                setup.near_walk = options.horizon_near_walk;
                setup.light_arrays = &light_arrays;
                float* mask = raw.viewMask(view);
                for (int py = row0; py < std::min(r, row0 + rows_per_task); ++py) {
                    for (int px = 0; px < r; ++px) {
                        const size_t pixel = size_t(py) * r + px;
                        mask[pixel] = im.render_pixel(im, setup, px, py, lights.data(),
                                                      lights_count, out.data(), c, record);
                        for (int l = 0; l < lights_count; ++l) {
                            float* dst = raw.image(view, l) + pixel * 3;
                            dst[0] = out[size_t(l)].x;
                            dst[1] = out[size_t(l)].y;
                            dst[2] = out[size_t(l)].z;
                        }
                    }
                }
                if (--remaining[vi] == 0 && progress) progress->advance();
            }
            counters.add(c);
        });
    if (progress) progress->finish();
    if (stats) {
        counters.addTo(stats);
        stats->trace_seconds += timer.seconds();
    }
    return raw;
}

Image Tracer::renderImage(const Direction& view, const Direction& light, TraceStats* stats) const {
    const Impl& im = *impl_;
    if (!(light.theta >= 0.0f && light.theta <= 0.5f * kPi + 1e-5f) || !std::isfinite(light.phi))
        throw Error("light theta " + std::to_string(degrees(light.theta)) +
                    " degrees outside [0, 90]");
    Timer timer;
    const ViewSetup setup = im.viewSetup(view);
    const glm::vec3 l = light.vector();
    const int r = im.resolution;
    Image image(r, r, 4);
    SharedCounters counters;
    tbb::parallel_for(tbb::blocked_range<int>(0, r), [&](const tbb::blocked_range<int>& rows) {
        Counters c;
        for (int py = rows.begin(); py != rows.end(); ++py) {
            for (int px = 0; px < r; ++px) {
                glm::vec3 out;
                const float coverage = im.render_pixel(im, setup, px, py, &l, 1, &out, c, nullptr);
                float* t = image.texel(px, py);
                t[0] = out.x;
                t[1] = out.y;
                t[2] = out.z;
                t[3] = coverage;
            }
        }
        counters.add(c);
    });
    if (stats) {
        counters.addTo(stats);
        stats->trace_seconds += timer.seconds();
    }
    return image;
}

nlohmann::json TraceStats::toJson() const {
    return {{"rays",
             {{"primary", primary_rays},
              {"shadow", shadow_rays},
              {"bounce", bounce_rays},
              {"total", primary_rays + shadow_rays + bounce_rays}}},
            {"light_evaluations", light_evaluations},
            {"horizon_decisions", horizon_decisions},
            {"reflectance_evaluations", reflectance_evaluations},
            {"primary_hits", hits},
            {"seconds", {{"setup", setup_seconds}, {"trace", trace_seconds}}}};
}

TraceStats& TraceStats::operator+=(const TraceStats& o) {
    primary_rays += o.primary_rays;
    shadow_rays += o.shadow_rays;
    bounce_rays += o.bounce_rays;
    light_evaluations += o.light_evaluations;
    horizon_decisions += o.horizon_decisions;
    reflectance_evaluations += o.reflectance_evaluations;
    hits += o.hits;
    setup_seconds += o.setup_seconds;
    trace_seconds += o.trace_seconds;
    return *this;
}

RawBtf traceBtf(const Scene& scene, const TraceOptions& options, TraceStats* stats) {
    return Tracer(scene, stats).traceBtf(options, stats);
}

Image renderImage(const Scene& scene, const Direction& view, const Direction& light,
                  TraceStats* stats) {
    return Tracer(scene, stats).renderImage(view, light, stats);
}

}  // namespace btf
