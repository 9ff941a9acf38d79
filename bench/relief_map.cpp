// Relief map construction time (thesis table 5.1: "reliefmap 0.69 s" for a 512 x 512 map, on
// an Intel Core i5-2400, 4 cores, C#), and the CPU reference tracer's throughput.
//
//   bench-relief_map [--threads N] [Google Benchmark flags, e.g. --benchmark_filter=Corrected]
//
// --threads N caps the TBB worker threads (the thesis machine had 4 cores); default: all.
//
// The height field is a sum of smooth Gaussian bumps of mixed sizes (a few large hills, many
// small stones), rescaled to [0, 1]; built here so the benchmark does not depend on the scene
// generators. Algorithm 2 (Corrected) at 512 x 512 is compared with the thesis's time;
// algorithm 1 (Original, O(texels^2)) only at small sizes, beside algorithm 2 at the same size.
// After the runs one line per comparison gives the measured ratios.
#include "core/relief_map.h"

#include <benchmark/benchmark.h>
#include <tbb/global_control.h>
#include <tbb/info.h>
#include <tbb/task_arena.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <random>
#include <string>
#include <utility>

using namespace btf;

namespace {

constexpr double kThesisSeconds512 = 0.69;  // thesis table 5.1, "reliefmap"

// Sum of `bumps` Gaussian bumps with radii in [0.01, 0.08] (u, v units), seeded, rescaled to
// [0, 1]. Each bump is summed over its 4-sigma window only.
Image bumpField(int size, int bumps, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    std::vector<double> sum(size_t(size) * size, 0.0);
    for (int b = 0; b < bumps; ++b) {
        const float cu = unit(rng), cv = unit(rng);
        const float radius = 0.01f + 0.07f * unit(rng) * unit(rng);  // mostly small
        const float amplitude = (0.3f + 0.7f * unit(rng)) * std::sqrt(radius / 0.08f);
        const int reach = int(std::ceil(4.0f * radius * float(size - 1)));
        const int ci = int(cu * float(size - 1)), cj = int((1.0f - cv) * float(size - 1));
        for (int j = std::max(0, cj - reach); j <= std::min(size - 1, cj + reach); ++j) {
            for (int i = std::max(0, ci - reach); i <= std::min(size - 1, ci + reach); ++i) {
                const float du = float(i) / float(size - 1) - cu;
                const float dv = 1.0f - float(j) / float(size - 1) - cv;
                sum[size_t(j) * size + i] +=
                    amplitude * std::exp(-(du * du + dv * dv) / (radius * radius));
            }
        }
    }
    double lo = sum[0], hi = sum[0];
    for (double s : sum) lo = std::min(lo, s), hi = std::max(hi, s);
    Image img(size, size, 1);
    for (size_t n = 0; n < sum.size(); ++n) img.data[n] = float((sum[n] - lo) / (hi - lo));
    return img;
}

const Image& field(int size) {
    static std::map<int, Image> cache;
    auto it = cache.find(size);
    if (it == cache.end()) it = cache.emplace(size, bumpField(size, size / 2 + 8, 7)).first;
    return it->second;
}

// Mean wall seconds per build, by key(), for the summary lines.
std::map<std::string, double>& seconds() {
    static std::map<std::string, double> s;
    return s;
}

// threads 0: all the process may use (--threads).
std::string key(ConeAlgorithm algorithm, int size, bool tiled, int threads) {
    return std::string(algorithm == ConeAlgorithm::Original ? "original" : "corrected") + "/" +
           std::to_string(size) + (tiled ? "/tiled" : "") +
           (threads > 0 ? "/threads" + std::to_string(threads) : "");
}

// Arguments: size, tiled (0/1), threads (0 = all; else a TBB arena of that many).
void buildBench(benchmark::State& state, ConeAlgorithm algorithm) {
    const int size = int(state.range(0));
    const bool tiled = state.range(1) != 0;
    const int threads = int(state.range(2));
    const Image& height = field(size);
    tbb::task_arena arena(threads > 0 ? threads : tbb::task_arena::automatic);
    double total = 0.0;
    for (auto _ : state) {
        const auto start = std::chrono::steady_clock::now();
        ReliefMap map =
            arena.execute([&] { return buildReliefMap(height, 0.1f, tiled, algorithm); });
        total += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        benchmark::DoNotOptimize(map.texels.data.data());
    }
    const double per_build = total / double(state.iterations());
    seconds()[key(algorithm, size, tiled, threads)] = per_build;
    state.counters["texels"] = double(size) * size;
    if (size == 512) {
        state.counters["thesis_s"] = kThesisSeconds512;
        state.counters["ours_over_thesis"] = per_build / kThesisSeconds512;
    }
}

void BM_Corrected(benchmark::State& state) {
    buildBench(state, ConeAlgorithm::Corrected);
}
void BM_Original(benchmark::State& state) {
    buildBench(state, ConeAlgorithm::Original);
}

BENCHMARK(BM_Corrected)
    ->Args({512, 0, 0})
    ->Args({512, 1, 0})
    ->Args({512, 0, 1})
    ->Args({64, 0, 0})
    ->Args({32, 0, 0})
    ->ArgNames({"size", "tiled", "threads"})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0)
    ->UseRealTime();
BENCHMARK(BM_Original)
    ->Args({64, 0, 0})
    ->Args({32, 0, 0})
    ->ArgNames({"size", "tiled", "threads"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// Reference tracer: random rays at 5-85 degrees elevation into the 512 x 512 map, 64 cone
// steps and 8 halvings (a shader-like budget), one thread.
void BM_TraceRelief(benchmark::State& state) {
    static const ReliefMap map = buildReliefMap(field(512), 0.1f, false);
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    int64_t hits = 0, rays = 0;
    for (auto _ : state) {
        const float e = (5.0f + 80.0f * unit(rng)) * 3.14159265f / 180.0f;
        const float a = 6.2831853f * unit(rng);
        const glm::vec3 dir(std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), -std::sin(e));
        const auto hit = traceRelief(map, {unit(rng), unit(rng), map.depth}, dir, 64, 8);
        hits += hit.has_value();
        ++rays;
        benchmark::DoNotOptimize(hit);
    }
    state.counters["rays_per_s"] = benchmark::Counter(double(rays), benchmark::Counter::kIsRate);
    state.counters["hit_fraction"] = double(hits) / double(std::max<int64_t>(rays, 1));
}
BENCHMARK(BM_TraceRelief);

}  // namespace

int main(int argc, char** argv) {
    int threads = tbb::info::default_concurrency();
    for (int a = 1; a + 1 < argc; ++a) {
        if (std::string(argv[a]) == "--threads") {
            threads = std::max(1, std::atoi(argv[a + 1]));
            for (int b = a; b + 2 <= argc; ++b) argv[b] = argv[b + 2];  // drop both arguments
            argc -= 2;
            break;
        }
    }
    const tbb::global_control limit(tbb::global_control::max_allowed_parallelism, size_t(threads));
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    const auto& s = seconds();
    const auto has = [&](const std::string& k) { return s.count(k) != 0; };
    const auto line = [&](const std::string& k, const char* what) {
        if (!has(k)) return;
        std::printf(
            "relief map 512x512 %s (algorithm 2): %.3f s; thesis table 5.1 (4 cores): "
            "%.2f s; ours / thesis = %.3f\n",
            what, s.at(k), kThesisSeconds512, s.at(k) / kThesisSeconds512);
    };
    const std::string all = std::to_string(threads) + " threads";
    line(key(ConeAlgorithm::Corrected, 512, false, 0), all.c_str());
    line(key(ConeAlgorithm::Corrected, 512, true, 0), (all + ", tiled").c_str());
    line(key(ConeAlgorithm::Corrected, 512, false, 1), "1 thread");
    for (int size : {32, 64}) {
        const std::string o = key(ConeAlgorithm::Original, size, false, 0);
        const std::string c = key(ConeAlgorithm::Corrected, size, false, 0);
        if (has(o) && has(c))
            std::printf("%dx%d: algorithm 1 %.4f s, algorithm 2 %.4f s; 1 / 2 = %.1f\n", size, size,
                        s.at(o), s.at(c), s.at(o) / s.at(c));
    }
    return 0;
}
