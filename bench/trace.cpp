// Stage 1 benchmarks: the tracer against a bare Embree loop over the same rays,
// the default scene's stage time, how time grows with resolution, spp and bounces, and the
// peak memory at R = 128. Every ratio is measured in one run.
//
//   bench-trace [--scene scenes/stones.json] [--set KEY=VALUE]... [--quick]
//               [--only stage|ratio|growth|horizon|tests] [--micro [google-benchmark flags]]
//
// --quick skips the R = 128 row and the slow rows of the growth table; --micro also runs the
// Google Benchmark micro-benchmarks (samplers, one primary ray); --only tests times the shadow
// tests alone (not part of the default run).
#include "synth/trace.h"
#include "bench/bare_loop.h"
#include "core/log.h"
#include "core/scene.h"
#include "core/shared_glsl.h"
#include "synth/horizon.h"
#include "synth/rng.h"
#include "synth/sampling.h"

#include <benchmark/benchmark.h>
#include <sys/resource.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

namespace {

using namespace btf;

std::string g_scene = BTF_SOURCE_DIR "/scenes/stones.json";
std::vector<std::string> g_sets;  // --set overrides applied to every scene
constexpr float kInfinity = std::numeric_limits<float>::infinity();

double peakMemoryGiB() {
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    return double(usage.ru_maxrss) / (1024.0 * 1024.0);
}

// CPU seconds (user + system, all threads) used by this process so far: unlike wall time it
// barely changes when other processes compete for the cores.
double cpuSeconds() {
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    return double(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
           1e-6 * double(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
}

Scene scene(std::vector<std::string> overrides) {
    overrides.insert(overrides.end(), g_sets.begin(), g_sets.end());
    return loadScene(g_scene, overrides);
}

void renderVersusBareLoop(bool quick) {
    std::printf("\n== Renderer vs bare rtcIntersect1/rtcOccluded1 loop, same rays, same mesh ==\n");
    const Scene s =
        scene({"btf.resolution=64", "btf.spp=1", "shadows=true", "interreflection.bounces=0"});
    const Tracer tracer(s);
    // All 81 views (13 M rays, 420 MB of logged rays), or every ninth with --quick (then the
    // renderer's time includes allocating all 81 views' output for 9: a lower ratio).
    // Rays per second of the tracer itself: a ray for every shadow test.
    TraceOptions options{false, {}, nullptr, false};
    for (int v = 0; v < kDirectionCount; v += quick ? 9 : 1) options.views.push_back(v);
    RayRecorder recorder;
    options.record = &recorder;
    TraceStats logged;
    tracer.traceBtf(options, &logged);
    std::vector<const std::vector<RecordedRay>*> logs;
    size_t calls = 0;
    for (const auto& log : recorder) {
        logs.push_back(&log);
        calls += log.size();
    }
    options.record = nullptr;
    const uint64_t rays = logged.primary_rays + logged.shadow_rays + logged.bounce_rays;
    // Best of 3 for both, interleaved, so a busy machine hurts both alike; wall and CPU time.
    double renderer = 1e30, bare = 1e30, renderer_cpu = 1e30, bare_cpu = 1e30;
    for (int run = 0; run < 3; ++run) {
        Timer timer;
        double cpu = cpuSeconds();
        tracer.traceBtf(options, nullptr);
        renderer = std::min(renderer, timer.seconds());
        renderer_cpu = std::min(renderer_cpu, cpuSeconds() - cpu);
        cpu = cpuSeconds();
        bare = std::min(bare, bench::bareLoop(tracer.mesh(), logs));
        bare_cpu = std::min(bare_cpu, cpuSeconds() - cpu);
    }
    const double per_call = double(rays) / double(calls);  // 1 unless tiled rays split
    std::printf("views %zu, R 64, spp 1, shadows on: %llu rays (%zu Embree calls), %d threads\n",
                options.views.size(), (unsigned long long)rays, calls,
                tbb::this_task_arena::max_concurrency());
    std::printf(
        "renderer  %.3f s wall %.3f s CPU  %.2f Mrays/s (shading, textures, output included)\n",
        renderer, renderer_cpu, double(rays) / renderer * 1e-6);
    std::printf("bare loop %.3f s wall %.3f s CPU  %.2f Mrays/s\n", bare, bare_cpu,
                double(calls) / bare * 1e-6);
    std::printf("ratio renderer / bare rays per second: %.3f wall, %.3f CPU (target >= 0.85)\n",
                bare / renderer * per_call, bare_cpu / renderer_cpu * per_call);
}

struct Row {
    std::string label;
    std::vector<std::string> overrides;
    int view_step = 1;  // trace every view_step-th view
};

void growthTable(bool quick) {
    std::printf("\n== How stage-1 time grows (default scene unless noted; 81 x 81 images) ==\n");
    std::printf("%-36s %5s %10s %13s %11s %8s %8s %8s %9s\n", "configuration", "views", "primary",
                "shadow+bounce", "no-ray tests", "setup s", "trace s", "CPU s", "Mray/CPUs");
    std::vector<Row> rows{
        {"R 32, spp 1, bounces 0", {"btf.resolution=32", "btf.spp=1"}},
        {"R 64, spp 1, bounces 0", {"btf.resolution=64", "btf.spp=1"}},
    };
    if (!quick) rows.push_back({"R 128, spp 1, bounces 0", {"btf.resolution=128", "btf.spp=1"}});
    rows.push_back({"R 32, spp 4, bounces 0", {"btf.resolution=32", "btf.spp=4"}});
    rows.push_back({"R 64, spp 4, bounces 0 (the scene's)", {"btf.resolution=64", "btf.spp=4"}});
    if (!quick) rows.push_back({"R 32, spp 16, bounces 0", {"btf.resolution=32", "btf.spp=16"}});
    // Interreflection on a 128^2 field (same generator, seed and depth), 16 samples.
    const std::vector<std::string> small{"height.size=128", "btf.resolution=32", "btf.spp=1",
                                         "interreflection.samples=16"};
    auto with = [&](std::string extra) {
        auto o = small;
        o.push_back(std::move(extra));
        return o;
    };
    rows.push_back({"128^2 field, R 32, bounces 0", with("interreflection.bounces=0")});
    rows.push_back(
        {"128^2 field, R 32, bounces 1 (16 s)", with("interreflection.bounces=1"), quick ? 9 : 3});
    if (!quick)
        rows.push_back(
            {"128^2 field, R 32, bounces 2 (16 s)", with("interreflection.bounces=2"), 3});
    for (const Row& row : rows) {
        const Scene s = scene(row.overrides);
        TraceStats stats;
        const Tracer tracer(s, &stats);
        TraceOptions options{false, {}, nullptr};
        for (int v = 0; v < kDirectionCount; v += row.view_step) options.views.push_back(v);
        const double cpu = cpuSeconds();
        tracer.traceBtf(options, &stats);
        const double trace_cpu = cpuSeconds() - cpu;
        const uint64_t rays = stats.primary_rays + stats.shadow_rays + stats.bounce_rays;
        // Shadow tests decided without a ray (unlit side, facet, top height, horizon walk).
        const uint64_t no_ray = stats.light_evaluations - stats.shadow_rays;
        std::printf("%-36s %5zu %10llu %13llu %11llu %8.2f %8.2f %8.2f %9.2f\n", row.label.c_str(),
                    options.views.size(), (unsigned long long)stats.primary_rays,
                    (unsigned long long)(stats.shadow_rays + stats.bounce_rays),
                    (unsigned long long)no_ray, stats.setup_seconds, stats.trace_seconds, trace_cpu,
                    double(rays) / trace_cpu * 1e-6);
    }
    std::printf("peak memory so far: %.2f GiB\n", peakMemoryGiB());
}

void defaultStage() {
    std::printf("\n== Default scene, 512^2 field, 64^2 images, 81 x 81, 1 spp, shadows on ==\n");
    const Scene s =
        scene({"btf.resolution=64", "btf.spp=1", "shadows=true", "interreflection.bounces=0"});
    TraceStats stats;
    Timer timer;
    const double cpu = cpuSeconds();
    const Tracer tracer(s, &stats);
    const RawBtf raw = tracer.traceBtf({false, {}, nullptr}, &stats);
    const double total = timer.seconds(), total_cpu = cpuSeconds() - cpu;
    benchmark::DoNotOptimize(raw.rgb.data());
    const int threads = tbb::this_task_arena::max_concurrency();
    std::printf(
        "setup %.2f s + trace %.2f s = %.2f s wall, %.2f CPU s (%.2f s per core over %d threads)\n",
        stats.setup_seconds, stats.trace_seconds, total, total_cpu, total_cpu / threads, threads);
    std::printf("target <= 5 s on 2 cores: CPU s / 2 is the time on 2 idle cores\n");
    std::printf("rays: %llu primary, %llu shadow; %llu light evaluations, %llu reflectances\n",
                (unsigned long long)stats.primary_rays, (unsigned long long)stats.shadow_rays,
                (unsigned long long)stats.light_evaluations,
                (unsigned long long)stats.reflectance_evaluations);
}

// The scene's own settings traced with a ray for every shadow test, with the horizon table
// alone and with the table and its near walk (synth/horizon.h), interleaved, best of 2: CPU
// seconds and rays.
void horizonStage(bool quick) {
    std::printf("\n== Shadow tests with and without the horizon table (the scene's settings) ==\n");
    const Scene s = scene({});
    TraceStats setup;
    double cpu = cpuSeconds();
    const Tracer tracer(s, &setup);
    std::printf("setup (BVH, normals, horizon table) %.2f CPU s\n", cpuSeconds() - cpu);
    TraceOptions options{false, {}, nullptr};
    for (int v = 0; v < kDirectionCount; v += quick ? 3 : 1) options.views.push_back(v);
    constexpr int kVariants = 3;
    const char* names[kVariants] = {"rays", "table", "table+near walk"};
    double best[kVariants] = {1e30, 1e30, 1e30};
    TraceStats stats[kVariants];
    for (int run = 0; run < 2; ++run)
        for (int h = 0; h < kVariants; ++h) {
            options.horizon = h > 0;
            options.horizon_near_walk = h == 2;
            TraceStats st;
            cpu = cpuSeconds();
            tracer.traceBtf(options, &st);
            best[h] = std::min(best[h], cpuSeconds() - cpu);
            stats[h] = st;
        }
    for (int h = 0; h < kVariants; ++h)
        std::printf(
            "%-16s views %zu: %.2f CPU s (%.3f of rays), %llu shadow rays, %llu decided "
            "without a ray\n",
            names[h], options.views.size(), best[h], best[h] / best[0],
            (unsigned long long)stats[h].shadow_rays,
            (unsigned long long)stats[h].horizon_decisions);
}

// The shadow tests alone on one thread, as the tracer asks them: random points of the
// scene's field lifted as the tracer lifts hits, toward every light above their triangle's
// plane, by the horizon table, its walks and the rays they leave; best of 5, CPU seconds
// (for comparing versions of the walks, which the whole trace's noise hides).
void horizonTests() {
    std::printf("\n== Shadow tests alone, one thread (the scene's field and lights) ==\n");
    const Scene s = scene({});
    const HeightFieldMesh mesh(s.height, s.depth, s.tiled);
    const float lift = glsl::rayLift(s.depth);
    std::vector<glm::vec3> lights;
    for (const Direction& d : s.btf.directions.directions()) lights.push_back(d.vector());
    const HorizonBounds bounds(mesh, lights.data(), int(lights.size()), lift);
    struct Test {
        glm::vec3 origin;
        int light;
        const uint8_t* record;  // the tracer finds it once per origin
    };
    std::vector<Test> tests;
    Rng rng(5, 0, 0, 0, 0);
    // Jittered points in raster order, as a view's pixels are traced.
    constexpr int kSide = 224;
    for (int n = 0; n < kSide * kSide; ++n) {
        const float u = (float(n % kSide) + rng.uniform()) / float(kSide);
        const float v = (float(n / kSide) + rng.uniform()) / float(kSide);
        const float x = u * float(mesh.cellsU()), y = v * float(mesh.cellsV());
        const int i = std::min(int(x), mesh.cellsU() - 1), k = std::min(int(y), mesh.cellsV() - 1);
        const float h00 = mesh.vertexHeight(i, k), h10 = mesh.vertexHeight(i + 1, k);
        const float h01 = mesh.vertexHeight(i, k + 1), h11 = mesh.vertexHeight(i + 1, k + 1);
        const bool lower = x - float(i) >= y - float(k);  // the triangle fu >= fv
        const float gu = (lower ? h10 - h00 : h11 - h01) * float(mesh.cellsU());
        const float gv = (lower ? h11 - h10 : h01 - h00) * float(mesh.cellsV());
        const glm::vec3 ng = glm::normalize(glm::vec3(-gu, -gv, 1.0f));
        const glm::vec3 origin(u, v, mesh.surfaceHeight(u, v) + lift / std::max(ng.z, 0.05f));
        for (int l = 0; l < int(lights.size()); ++l)
            if (glm::dot(ng, lights[size_t(l)]) > 0.0f)
                tests.push_back({origin, l, bounds.record(origin)});
    }
    double best = 1e30;
    uint64_t rays = 0, occluded = 0;
    for (int run = 0; run < 5; ++run) {
        rays = occluded = 0;
        const double cpu = cpuSeconds();
        for (const Test& t : tests) {
            float tnear = 0.0f;
            HorizonBounds::Shadow d = bounds.test(t.record, t.origin, t.light, true, &tnear);
            if (d == HorizonBounds::Shadow::Undecided) {
                ++rays;
                d = mesh.occluded(t.origin, lights[size_t(t.light)], tnear, kInfinity)
                        ? HorizonBounds::Shadow::Occluded
                        : HorizonBounds::Shadow::InView;
            }
            occluded += d == HorizonBounds::Shadow::Occluded;
        }
        best = std::min(best, cpuSeconds() - cpu);
    }
    std::printf("%zu tests: %.3f CPU s (%.1f ns each), %llu rays, %llu occluded\n", tests.size(),
                best, best / double(tests.size()) * 1e9, (unsigned long long)rays,
                (unsigned long long)occluded);
}

// --- micro-benchmarks ------------------------------------------------------------------------

void BM_CosineSample(benchmark::State& state) {
    Rng rng(1, 0, 0, 0, 0);
    for (auto _ : state)
        benchmark::DoNotOptimize(sampleCosineHemisphere({rng.uniform(), rng.uniform()}));
}
BENCHMARK(BM_CosineSample);

void BM_BeckmannMixtureSample(benchmark::State& state) {
    Rng rng(1, 0, 0, 0, 0);
    const LobeMixture mixture(DiffuseModel::OrenNayar, SpecularModel::CookTorrance,
                              {0.5f, 0.5f, 0.5f, 0.3f}, {0.04f, 0.04f, 0.04f, 0.3f});
    const glm::vec3 wo(0.3f, 0.2f, 0.93f);
    glm::vec3 wi;
    for (auto _ : state) {
        benchmark::DoNotOptimize(
            mixture.sample(wo, rng.uniform(), {rng.uniform(), rng.uniform()}, &wi));
        benchmark::DoNotOptimize(mixture.pdf(wo, wi));
    }
}
BENCHMARK(BM_BeckmannMixtureSample);

}  // namespace

int main(int argc, char** argv) {
    bool quick = false, micro = false;
    std::string only;
    std::vector<char*> rest{argv[0]};
    for (int i = 1; i < argc; ++i) {
        if (!std::strcmp(argv[i], "--quick"))
            quick = true;
        else if (!std::strcmp(argv[i], "--micro"))
            micro = true;
        else if (!std::strcmp(argv[i], "--scene") && i + 1 < argc)
            g_scene = argv[++i];
        else if (!std::strcmp(argv[i], "--only") && i + 1 < argc)
            only = argv[++i];
        else if (!std::strcmp(argv[i], "--set") && i + 1 < argc)
            g_sets.push_back(argv[++i]);
        else
            rest.push_back(argv[i]);
    }
    setLogLevel(LogLevel::Quiet);
    try {
        if (only.empty() || only == "stage") defaultStage();
        if (only.empty() || only == "ratio") renderVersusBareLoop(quick);
        if (only.empty() || only == "growth") growthTable(quick);
        if (only.empty() || only == "horizon") horizonStage(quick);
        if (only == "tests") horizonTests();
    } catch (const std::exception& e) {
        std::fprintf(stderr, "bench-trace: %s\n", e.what());
        return 1;
    }
    if (micro) {
        int n = int(rest.size());
        benchmark::Initialize(&n, rest.data());
        benchmark::RunSpecifiedBenchmarks();
    }
    return 0;
}
