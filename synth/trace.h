// Stage 1 of btf-synth: the BTF images, ray traced with Embree (thesis section 3.1,
// with Embree in place of the thesis's relief-mapping renderer).
//
// For every view of the 81-direction set: orthographic primary rays through the rectified
// image (thesis eq. 3.9, core/projection.h), btf.spp stratified samples per pixel. Each hit
// is shaded for every light of the set with shaders/lighting.glsl (through core/lighting.h),
// times a shadow ray when the scene asks for shadows. The primary hits (and any
// interreflection path vertices) are traced once per view and pixel and reused for all
// lights; lights only add shadow rays.
//
// Pixel value: the mean radiance over the samples that hit the surface (not premultiplied
// by coverage); coverage (the mask) = fraction of samples that hit. A pixel with no hit is 0
// with coverage 0. Radiance per sample (thesis eq. 3.5):
//     L = Ta + E0 * V(l) * (f_d + f_s) max(n.l, 0)  [+ interreflection]
// - n is the shading normal ReliefMap::normalAt(u, v) on height-field triangles: the GL
//   relief renderer reconstructs the same surface and the same normals from the relief map
//   (README, "Surface"), so the two renderers agree; side walls use their face normal.
// - V(l) = 0 when the light lies behind the hit triangle's geometric plane (the solid
//   itself is in the way, as for the relief renderer's shadow ray that starts below the
//   surface) or a shadow ray toward l meets the surface; 1 without shadows.
// - Interreflection (interreflection.bounces > 0): interreflection.samples paths per hit,
//   each up to `bounces` bounces, directions importance sampled from the hit's BRDF
//   (synth/sampling.h), with next-event estimation toward every light (shadow rays) at each
//   path vertex. The paths do not depend on the light, so they too are traced once and
//   reused for all 81 lights. Escaping rays see nothing (no sky). The ambient Ta is added
//   at the primary hit only: the thesis adds it "without any lighting calculation" as the
//   surface's own ambient term (section 3.1.1), it is not light that other points reflect,
//   and the GL relief renderer adds it once per pixel too. A bounce that leaves below the
//   hit triangle's plane (possible with interpolated normals) ends its path.
//
// Only what the scene calls for is simulated: no shadow rays when shadows are
// off, the field is flat (no light above the horizon can be occluded), the hit lies at the
// field's top height or on a side wall (nothing can lie toward any light there) or the
// reflectance toward that light is 0 (n.l <= 0); no bounce rays at 0 bounces, on a flat
// field (it cannot see itself) or from walls (they face away from the block); no specular
// work for specular model `none`; no light work at all when E0 = 0 or both models are `none`.
//
// Determinism: sample positions and paths draw from synth/rng.h streams keyed by (seed,
// view, pixel, sample, pass), so images are bit-identical for any thread count.
#pragma once

#include "core/directions.h"
#include "core/image.h"
#include "core/relief_map.h"
#include "core/scene.h"
#include "synth/mesh.h"
#include "synth/raw_btf.h"

#include <tbb/enumerable_thread_specific.h>
#include <nlohmann/json.hpp>

#include <cstdint>
#include <memory>
#include <vector>

namespace btf {

// Per-thread logs of every Embree call (bench/trace.cpp replays them in a bare loop).
using RayRecorder = tbb::enumerable_thread_specific<std::vector<RecordedRay>>;

struct TraceOptions {
    bool progress = true;           // progress by view on stderr (core/log.h Progress)
    std::vector<int> views;         // views to trace, indices into the set; empty = all 81.
                                    // Views not traced stay 0 with coverage 0.
    RayRecorder* record = nullptr;  // benchmarks only: log every Embree call
    // Decide shadow tests by the horizon table where the field has one (synth/horizon.h):
    // the same images, bit for bit, with fewer rays.
    bool horizon = true;
    // Where the field has no table (tiled), decide by the horizon walk instead: the same
    // images again, but the walk costs more than the Embree rays it saves, so only on request.
    bool horizon_walk = false;
    // With the table: walk the near stretch the table leaves open (HorizonBounds::test).
    bool horizon_near_walk = true;
};

struct TraceStats {
    // Logical rays (a tiled ray crossing several tiles counts once).
    uint64_t primary_rays = 0;
    uint64_t shadow_rays = 0;
    uint64_t bounce_rays = 0;
    // (hit or path vertex, light) pairs shaded; minus shadow_rays, the shadow tests that
    // needed no ray (unlit side, light behind the facet, top height, wall, shadows off,
    // flat field, decided by the horizon table or walk).
    uint64_t light_evaluations = 0;
    // Of those, the tests the horizon table or walk decided without a ray (synth/horizon.h).
    uint64_t horizon_decisions = 0;
    // Of those, the pairs lit (unshadowed, n.l > 0) whose reflectance was evaluated.
    uint64_t reflectance_evaluations = 0;
    uint64_t hits = 0;         // primary samples that hit the surface
    double setup_seconds = 0;  // mesh + BVH + shading-normal map + horizon pyramid and table
    double trace_seconds = 0;  // rendering
    nlohmann::json toJson() const;
    TraceStats& operator+=(const TraceStats& other);
};

// The scene prepared for tracing: the Embree mesh, the shading normals and the textures.
// Build once, render many times; thread-safe for concurrent renders.
class Tracer {
public:
    // Throws Error if the scene's textures do not have the channels core/scene.h promises
    // (Ta RGB, Td and Ts RGBA; 1 and 3 channels are accepted as grey / alpha 0) or Embree fails.
    // `relief`: the scene's relief map when the caller has built it anyway (the package needs
    // it), so its normals are not derived twice; otherwise the tracer derives the shading
    // normals alone (no cone ratios). Must match the scene's height map, depth and tiling.
    explicit Tracer(const Scene& scene, TraceStats* stats = nullptr,
                    const ReliefMap* relief = nullptr);
    ~Tracer();
    Tracer(const Tracer&) = delete;
    Tracer& operator=(const Tracer&) = delete;

    // The raw BTF: every view in options.views (default all 81) against all 81 lights.
    RawBtf traceBtf(const TraceOptions& options = {}, TraceStats* stats = nullptr) const;

    // One rectified image, btf.resolution^2, for any view/light pair (radians; view theta in
    // [0, pi/2], light theta in [0, pi/2]): RGBA, A = coverage. For a pair of the set it
    // equals the BTF's image bit for bit.
    Image renderImage(const Direction& view, const Direction& light,
                      TraceStats* stats = nullptr) const;

    const HeightFieldMesh& mesh() const;

    struct Impl;

private:
    std::unique_ptr<Impl> impl_;
};

// Convenience: build a Tracer and run it once.
RawBtf traceBtf(const Scene& scene, const TraceOptions& options = {}, TraceStats* stats = nullptr);
Image renderImage(const Scene& scene, const Direction& view, const Direction& light,
                  TraceStats* stats = nullptr);

}  // namespace btf
