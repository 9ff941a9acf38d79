// Synthesis accuracy against time (the evaluation report's first section): how close the traced BTF images come to
// a high-sample reference, and what each setting costs, for the three knobs of stage 1
// (synth/trace.h):
//   spp              btf.spp in {1, 2, 4, 8, 16, 64} (pixel integration: edges, shadow
//                    boundaries, sub-pixel relief);
//   height           height.size in {128, 256, 512} at a fixed spp (how finely the surface
//                    is described: the generators draw the same surface at any size,
//                    core/generators.h, and the maps follow the height map's size);
//   interreflection  interreflection.bounces in {0, 1, 2} x samples in {4, 16, 64}, on a
//                    scene where interreflection matters (scenes/vgroove.json: Lambert
//                    V-grooves that see each other).
// Only BTF images are compared: every setting renders the same rectified framing
// (core/projection.h), so pixel (x, y) of image (view, light) is the same patch of surface
// whatever the spp or the height map's size.
//
// References (high-sample runs of the same scene):
//   spp, height: btf.spp = --reference-spp on the finest height map, traced twice with seeds
//     1 and 2 (the settings use seed 0, so no setting shares a random stream with it) and
//     pooled over the hit samples. The two halves are independent, so their difference
//     measures the reference's own noise: its MSE against the truth is about
//     MSE(half 1, half 2) / 4 (each half has variance s^2, the pooled mean s^2 / 2 and the
//     difference 2 s^2). That floor is reported; a setting whose error is near it is
//     limited by the reference, not by its own samples.
//   interreflection: --ir-reference-bounces bounces x --ir-reference-samples paths at the
//     settings' spp and seed, so the pixel jitter is the same and the error is that of the
//     interreflection estimate alone (and of the bounces left out). Path j of a sample draws
//     from the same stream in every run (synth/rng.h), so a setting's n paths are the first
//     n of the reference's N: the measured MSE is s^2/n - s^2/N + bias^2, which
//     underestimates the variance term by a fraction n/N (6 % at 64 of 1024).
//
// Error: mean over the traced views, all 81 lights, pixels and R, G, B of the squared
// difference to the reference, each pixel weighted by the reference's coverage (the fraction
// of the pixel the surface covers). Pixels the surface does not reach carry no appearance
// (stage 2 fills them by its border mode), and a pixel the surface only grazes counts for
// the area it has. A setting's pixel that no sample hit counts as 0 radiance.
//
// Time: the tracer's own wall clock for the traced views (TraceStats::trace_seconds; it
// includes allocating the 81-view output), best of up to --repeats runs while a run takes
// under a second (a short run is the most exposed to other processes), with CPU seconds
// beside it. The mesh, BVH and shading normals (setup) are timed apart: they are paid once
// per scene, not per view. Only a subset of the views is traced (--views), with all 81
// lights, so the sweep stays affordable; time grows linearly with the number of views.
//
//   bench-synth_sweep [--scene S.json] [--set KEY=VALUE]... [--ir-scene S.json]
//                     [--ir-set KEY=VALUE]... [--resolution R] [--ir-resolution R]
//                     [--views N] [--groups spp,height,interreflection] [--small]
//                     [--spps A,B,..] [--heights A,B,..] [--bounces A,B,..] [--samples A,B,..]
//                     [--reference-spp N] [--height-spp N] [--ir-spp N]
//                     [--ir-reference-samples N] [--ir-reference-bounces N] [--repeats N]
//                     [--threads N] [--json OUT]
//
// Defaults: stones at R = 64 (the thesis's), vgroove at its own R = 32 and 1 spp, 3 views
// (every 27th: theta 0, 51, 68 degrees), reference 2 x 256 spp, height maps at 16 spp,
// interreflection reference 3 bounces x 1024 paths; --set applies to the main scene,
// --ir-set to the interreflection scene. --small: R = 16, 2 views and a few settings, for
// the report's quick mode (flags after it still apply). Prints a table; --json writes the
// references and one row per setting (group, setting, seconds, cpu_seconds, mse, rays, ...).
#include "bench/bench_util.h"
#include "core/directions.h"
#include "core/error.h"
#include "core/log.h"
#include "core/scene.h"
#include "synth/trace.h"

#include <sys/resource.h>
#include <tbb/global_control.h>
#include <tbb/task_arena.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

using namespace btf;
using nlohmann::json;

namespace {

// CPU seconds (user + system, all threads) of this process so far.
double cpuSeconds() {
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    return double(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
           1e-6 * double(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
}

// Non-negative integers separated by commas (every count this program takes).
std::vector<int> parseList(const std::string& text, const std::string& flag) {
    std::vector<int> out;
    for (const std::string& item : bench::split(text, ','))
        out.push_back(bench::parseCount(item, flag, 0, 1 << 20));
    return out;
}

// The traced views only (a RawBtf holds all 81, 322 MB at R = 64).
struct Images {
    int resolution = 0;
    std::vector<float> rgb;   // [((view slot * 81 + light) * R * R + pixel) * 3 + c]
    std::vector<float> mask;  // [view slot * R * R + pixel]
};

Images extract(const RawBtf& raw, const std::vector<int>& views) {
    Images out;
    out.resolution = raw.resolution;
    const size_t pixels = raw.pixelCount();
    for (int v : views) {
        out.mask.insert(out.mask.end(), raw.viewMask(v), raw.viewMask(v) + pixels);
        for (int l = 0; l < kDirectionCount; ++l)
            out.rgb.insert(out.rgb.end(), raw.image(v, l), raw.image(v, l) + pixels * 3);
    }
    return out;
}

// Two runs pooled over their hit samples: per pixel the coverage-weighted mean of the two values
// (what one run with both runs' samples would have averaged) and the mean coverage.
Images pool(const Images& a, const Images& b) {
    Images out = a;
    const size_t pixels = size_t(a.resolution) * a.resolution;
    for (size_t vp = 0; vp < a.mask.size(); ++vp) {
        const float ca = a.mask[vp], cb = b.mask[vp];
        out.mask[vp] = 0.5f * (ca + cb);
        // Neither run hit the pixel: it stays 0 (and weighs 0), no 0 / 0.
        const float total = ca + cb;
        const float wa = total > 0.0f ? ca / total : 0.0f, wb = total > 0.0f ? cb / total : 0.0f;
        const size_t view = vp / pixels, pixel = vp % pixels;
        for (int l = 0; l < kDirectionCount; ++l) {
            const size_t base = ((view * kDirectionCount + size_t(l)) * pixels + pixel) * 3;
            for (size_t c = 0; c < 3; ++c)
                out.rgb[base + c] = wa * a.rgb[base + c] + wb * b.rgb[base + c];
        }
    }
    return out;
}

// Coverage-weighted RGB MSE of x against ref, weights = ref's coverage (see the top).
double weightedMse(const Images& x, const Images& ref) {
    const size_t pixels = size_t(ref.resolution) * ref.resolution;
    double sum = 0.0, weight = 0.0;
    for (size_t vp = 0; vp < ref.mask.size(); ++vp) {
        const double w = ref.mask[vp];
        if (w <= 0.0) continue;
        const size_t view = vp / pixels, pixel = vp % pixels;
        double e = 0.0;
        for (int l = 0; l < kDirectionCount; ++l) {
            const size_t base = ((view * kDirectionCount + size_t(l)) * pixels + pixel) * 3;
            for (size_t c = 0; c < 3; ++c) {
                const double d = double(x.rgb[base + c]) - double(ref.rgb[base + c]);
                e += d * d;
            }
        }
        sum += w * e;
        weight += w;
    }
    // A reference that covers nothing has no error to measure: say so instead of 0 / 0.
    if (weight <= 0.0) throw Error("the reference covers no pixel of the traced views");
    return sum / (weight * kDirectionCount * 3.0);
}

// Coverage-weighted mean square of ref's RGB: the scale the errors compare with.
double weightedMeanSquare(const Images& ref) {
    Images zero = ref;
    std::fill(zero.rgb.begin(), zero.rgb.end(), 0.0f);
    return weightedMse(zero, ref);
}

struct Measured {
    Images images;
    double seconds = 0.0;  // best wall time of traceBtf
    double cpu_seconds = 0.0;
    double setup_seconds = 0.0;
    int runs = 0;
    TraceStats stats;  // of one run
    json traced;       // what the loaded scene asked for (after every override)
};

uint64_t totalRays(const TraceStats& s) {
    return s.primary_rays + s.shadow_rays + s.bounce_rays;
}

std::string str(int n) {
    return std::to_string(n);
}

// Traces settings of a scene on the sweep's views and keeps the results by setting, so a setting
// two groups share (16 spp on the finest map) is traced once.
class Sweep {
public:
    Sweep(std::vector<int> views, int repeats) : views_(std::move(views)), repeats_(repeats) {}

    const std::vector<int>& views() const { return views_; }
    int repeats() const { return repeats_; }

    // Traces `file` with `overrides` (later ones win). Reruns the trace while the best run is under
    // kRepeatBelow seconds, up to `repeats` runs in all (1 for a reference, whose time is reported
    // but not compared).
    const Measured& measure(const std::string& file, const std::vector<std::string>& overrides,
                            int repeats) {
        std::string key = file;
        for (const std::string& o : overrides) key += "|" + o;
        auto found = cache_.find(key);
        if (found != cache_.end()) return found->second;

        const Scene scene = loadScene(file, overrides);
        Measured m;
        m.traced = {{"resolution", scene.btf.resolution}, {"spp", scene.btf.spp},
                    {"height_size", scene.height.width},  {"bounces", scene.bounces},
                    {"samples", scene.bounce_samples},    {"seed", scene.btf.seed}};
        TraceStats setup;
        const Tracer tracer(scene, &setup);
        m.setup_seconds = setup.setup_seconds;
        const TraceOptions options{false, views_, nullptr};
        double best = 1e300, best_cpu = 1e300;
        while (m.runs < repeats && (m.runs == 0 || best < kRepeatBelow)) {
            TraceStats stats;
            const double cpu = cpuSeconds();
            const RawBtf raw = tracer.traceBtf(options, &stats);
            best_cpu = std::min(best_cpu, cpuSeconds() - cpu);
            best = std::min(best, stats.trace_seconds);
            if (m.runs == 0) {
                m.images = extract(raw, views_);
                m.stats = stats;
            }
            ++m.runs;
        }
        m.seconds = best;
        m.cpu_seconds = best_cpu;
        return cache_.emplace(key, std::move(m)).first->second;
    }

    // Drops the kept images (a scene's group is done).
    void forget() { cache_.clear(); }

    static constexpr double kRepeatBelow = 1.0;  // seconds

private:
    std::vector<int> views_;
    int repeats_;
    std::map<std::string, Measured> cache_;
};

struct Reference {
    std::string name;
    std::string description;
    Images images;
    double seconds = 0.0;
    double floor_mse = -1.0;  // < 0: not measured
    double mean_square = 0.0;
    uint64_t rays = 0;
};

// What the sweep reports: one row per setting, the references, the printed table.
class Output {
public:
    Output() {
        std::printf("%-16s %-22s %9s %9s %9s %5s %12s %12s\n", "group", "setting", "trace s",
                    "CPU s", "setup s", "runs", "rays", "MSE");
    }

    void addReference(const Reference& r) {
        // A reference's images are finite (the tracer guarantees it); its mean square is 0 only for
        // an all-black scene, which the report cannot scale by: say so.
        if (!(r.mean_square > 0.0))
            throw Error("reference " + r.name + " is black: no error to compare with");
        json j = {{"description", r.description},
                  {"seconds", r.seconds},
                  {"mean_square", r.mean_square},
                  {"rays", r.rays}};
        if (r.floor_mse >= 0.0) j["floor_mse"] = r.floor_mse;
        references[r.name] = j;
        std::printf("reference %s: %s, %.3f s, mean square %.4g", r.name.c_str(),
                    r.description.c_str(), r.seconds, r.mean_square);
        if (r.floor_mse >= 0.0) std::printf(", own noise (MSE) %.4g", r.floor_mse);
        std::printf("\n");
        std::fflush(stdout);
    }

    void addRow(const std::string& group, const std::string& setting, const Reference& ref,
                const std::vector<std::string>& overrides, const Measured& m) {
        const double mse = weightedMse(m.images, ref.images);
        rows.push_back({{"group", group},
                        {"setting", setting},
                        {"reference", ref.name},
                        {"overrides", overrides},
                        {"traced", m.traced},
                        {"seconds", m.seconds},
                        {"cpu_seconds", m.cpu_seconds},
                        {"setup_seconds", m.setup_seconds},
                        {"runs", m.runs},
                        {"mse", mse},
                        {"rays", totalRays(m.stats)},
                        {"primary_rays", m.stats.primary_rays},
                        {"shadow_rays", m.stats.shadow_rays},
                        {"bounce_rays", m.stats.bounce_rays}});
        std::printf("%-16s %-22s %9.3f %9.3f %9.3f %5d %12llu %12.4g\n", group.c_str(),
                    setting.c_str(), m.seconds, m.cpu_seconds, m.setup_seconds, m.runs,
                    (unsigned long long)totalRays(m.stats), mse);
        std::fflush(stdout);
    }

    json rows = json::array();
    json references = json::object();
};

struct Options {
    std::string scene = BTF_SOURCE_DIR "/scenes/stones.json";
    std::string ir_scene = BTF_SOURCE_DIR "/scenes/vgroove.json";
    std::vector<std::string> sets, ir_sets;
    int resolution = 64;
    int ir_resolution = 0;  // 0: the interreflection scene's own
    int views = 3;
    std::vector<std::string> groups{"spp", "height", "interreflection"};
    std::vector<int> spps{1, 2, 4, 8, 16, 64};
    std::vector<int> heights{128, 256, 512};
    std::vector<int> bounces{0, 1, 2};
    std::vector<int> samples{4, 16, 64};
    int reference_spp = 256;
    int height_spp = 16;
    int ir_spp = 1;
    int ir_reference_samples = 1024;
    int ir_reference_bounces = 3;
    int repeats = 3;
    int threads = 0;
    std::string json_out;
};

void useSmall(Options& o) {
    o.resolution = 16;
    o.ir_resolution = 16;
    o.views = 2;
    o.spps = {1, 4, 16};
    o.heights = {128, 512};
    o.bounces = {0, 1};
    o.samples = {4, 16};
    o.reference_spp = 64;
    o.height_spp = 4;
    o.ir_reference_samples = 64;
    o.ir_reference_bounces = 2;
    o.repeats = 1;
}

bool has(const std::vector<std::string>& list, const std::string& item) {
    return std::find(list.begin(), list.end(), item) != list.end();
}

std::vector<std::string> with(std::vector<std::string> list, const std::vector<std::string>& more) {
    list.insert(list.end(), more.begin(), more.end());
    return list;
}

// spp and height-map size on the main scene, against one two-seed reference on the finest height
// map.
void stonesGroups(const Options& o, Sweep& sweep, Output& out) {
    const std::vector<std::string> base = with(o.sets, {"btf.resolution=" + str(o.resolution)});
    const int finest = *std::max_element(o.heights.begin(), o.heights.end());
    Reference ref;
    ref.name = "stones";
    ref.description =
        str(o.reference_spp) + " spp x 2 seeds (1, 2) pooled, " + str(finest) + "^2 height map";
    Images halves[2];
    for (int h = 0; h < 2; ++h) {
        const Measured& m =
            sweep.measure(o.scene,
                          with(base, {"btf.spp=" + str(o.reference_spp),
                                      "height.size=" + str(finest), "btf.seed=" + str(h + 1)}),
                          1);
        halves[h] = m.images;
        ref.seconds += m.seconds;
        ref.rays += totalRays(m.stats);
        sweep.forget();
    }
    ref.images = pool(halves[0], halves[1]);
    ref.floor_mse = weightedMse(halves[0], halves[1]) / 4.0;
    ref.mean_square = weightedMeanSquare(ref.images);
    out.addReference(ref);

    auto add = [&](const std::string& group, const std::string& setting,
                   const std::vector<std::string>& overrides) {
        const std::vector<std::string> all = with(base, overrides);
        out.addRow(group, setting, ref, all, sweep.measure(o.scene, all, sweep.repeats()));
    };
    if (has(o.groups, "spp"))
        for (int spp : o.spps)
            add("spp", "spp " + str(spp),
                {"btf.spp=" + str(spp), "height.size=" + str(finest), "btf.seed=0"});
    if (has(o.groups, "height"))
        for (int size : o.heights)
            add("height", str(size) + "^2 field",
                {"btf.spp=" + str(o.height_spp), "height.size=" + str(size), "btf.seed=0"});
    sweep.forget();
}

// Bounces x paths on the interreflection scene, against a nested same-seed reference.
void interreflectionGroup(const Options& o, Sweep& sweep, Output& out) {
    std::vector<std::string> base = o.ir_sets;
    if (o.ir_resolution > 0) base.push_back("btf.resolution=" + str(o.ir_resolution));
    base = with(base, {"btf.spp=" + str(o.ir_spp), "btf.seed=0"});
    Reference ref;
    ref.name = "interreflection";
    ref.description = str(o.ir_reference_bounces) + " bounces x " + str(o.ir_reference_samples) +
                      " paths, " + str(o.ir_spp) + " spp, seed 0 (the settings' jitter)";
    {
        const Measured& m =
            sweep.measure(o.ir_scene,
                          with(base, {"interreflection.bounces=" + str(o.ir_reference_bounces),
                                      "interreflection.samples=" + str(o.ir_reference_samples)}),
                          1);
        ref.images = m.images;
        ref.seconds = m.seconds;
        ref.rays = totalRays(m.stats);
    }
    ref.mean_square = weightedMeanSquare(ref.images);
    out.addReference(ref);
    for (int b : o.bounces) {
        // Without bounces the path count does nothing: one row.
        for (int n : b == 0 ? std::vector<int>{0} : o.samples) {
            std::vector<std::string> all = with(base, {"interreflection.bounces=" + str(b)});
            if (b > 0) all.push_back("interreflection.samples=" + str(n));
            const std::string setting =
                b == 0 ? "0 bounces"
                       : str(b) + (b == 1 ? " bounce x " : " bounces x ") + str(n) + " paths";
            out.addRow("interreflection", setting, ref, all,
                       sweep.measure(o.ir_scene, all, sweep.repeats()));
        }
    }
    sweep.forget();
}

void writeJson(const Options& o, const Sweep& sweep, const Output& out) {
    // The threads TBB may use under --threads, as btf-synth --stats reports them.
    const size_t threads = std::min<size_t>(
        size_t(tbb::this_task_arena::max_concurrency()),
        tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism));
    const std::string timing = "trace wall seconds for the traced views (all 81 lights), " +
                               (sweep.repeats() > 1 ? "best of up to " + str(sweep.repeats()) +
                                                          " runs while a run is under 1 s"
                                                    : std::string("one run"));
    const json doc = {{"bench", "synth_sweep"},
                      {"scene", o.scene},
                      {"ir_scene", o.ir_scene},
                      {"sets", o.sets},
                      {"ir_sets", o.ir_sets},
                      {"resolution", o.resolution},
                      {"ir_resolution", o.ir_resolution},
                      {"views", sweep.views()},
                      {"threads", threads},
                      {"timing", timing},
                      {"error",
                       "RGB MSE against the reference over the traced views, all lights, "
                       "weighted by the reference's pixel coverage"},
                      {"references", out.references},
                      {"rows", out.rows}};
    bench::writeJson(doc, o.json_out, 2);
}

int run(const Options& o) {
    const auto limit = bench::limitThreads(o.threads);
    for (const std::string& g : o.groups)
        if (g != "spp" && g != "height" && g != "interreflection")
            throw Error("--groups: unknown group '" + g + "' (spp, height, interreflection)");
    if (o.views < 1 || o.views > kDirectionCount)
        throw Error("--views must be in [1, 81], got " + str(o.views));
    if (o.heights.empty()) throw Error("--heights: give at least one size");
    // Every (81 / N)-th view from 0: with N = 3, theta 0, 51 and 68 degrees.
    std::vector<int> views;
    for (int i = 0; i < o.views; ++i) views.push_back(i * (kDirectionCount / o.views));
    Sweep sweep(views, std::max(1, o.repeats));
    Output out;
    if (has(o.groups, "spp") || has(o.groups, "height")) stonesGroups(o, sweep, out);
    if (has(o.groups, "interreflection")) interreflectionGroup(o, sweep, out);
    if (!o.json_out.empty()) writeJson(o, sweep, out);
    return 0;
}

const char* kUsage =
    "usage: bench-synth_sweep [--scene S.json] [--set KEY=VALUE]... "
    "[--ir-scene S.json]\n"
    "         [--ir-set KEY=VALUE]... [--resolution R] [--ir-resolution R] "
    "[--views N]\n"
    "         [--groups spp,height,interreflection] [--small] [--spps A,B,..]\n"
    "         [--heights A,B,..] [--bounces A,B,..] [--samples A,B,..] "
    "[--reference-spp N]\n"
    "         [--height-spp N] [--ir-spp N] [--ir-reference-samples N]\n"
    "         [--ir-reference-bounces N] [--repeats N] [--threads N] [--json "
    "OUT.json]\n";

// The flags that take one integer, and those that take a list, by the field they set.
const std::pair<const char*, int Options::*> kNumberFlags[] = {
    {"--resolution", &Options::resolution},
    {"--ir-resolution", &Options::ir_resolution},
    {"--views", &Options::views},
    {"--reference-spp", &Options::reference_spp},
    {"--height-spp", &Options::height_spp},
    {"--ir-reference-samples", &Options::ir_reference_samples},
    {"--ir-reference-bounces", &Options::ir_reference_bounces},
    {"--repeats", &Options::repeats},
    {"--threads", &Options::threads},
    {"--ir-spp", &Options::ir_spp}};
const std::pair<const char*, std::vector<int> Options::*> kListFlags[] = {
    {"--spps", &Options::spps},
    {"--heights", &Options::heights},
    {"--bounces", &Options::bounces},
    {"--samples", &Options::samples}};

// Applies the flag at argv[i] (and its value, advancing i); false for an unknown flag or one
// missing its value.
bool parseFlag(Options& o, int argc, char** argv, int& i) {
    const std::string arg = argv[i];
    if (arg == "--small") return true;  // applied before the other flags
    if (i + 1 >= argc) return false;
    for (const auto& [flag, field] : kNumberFlags)
        if (arg == flag) {
            const std::vector<int> list = parseList(argv[++i], arg);
            if (list.size() != 1) throw Error(arg + ": expected one integer");
            o.*field = list[0];
            return true;
        }
    for (const auto& [flag, field] : kListFlags)
        if (arg == flag) {
            o.*field = parseList(argv[++i], arg);
            return true;
        }
    if (arg == "--scene")
        o.scene = argv[++i];
    else if (arg == "--ir-scene")
        o.ir_scene = argv[++i];
    else if (arg == "--set")
        o.sets.push_back(argv[++i]);
    else if (arg == "--ir-set")
        o.ir_sets.push_back(argv[++i]);
    else if (arg == "--json")
        o.json_out = argv[++i];
    else if (arg == "--groups")
        o.groups = bench::split(argv[++i], ',');
    else
        return false;
    return true;
}

int parseAndRun(int argc, char** argv) {
    Options o;
    // --small first, so flags after it still override its choices whatever their order.
    for (int i = 1; i < argc; ++i)
        if (std::string(argv[i]) == "--small") useSmall(o);
    for (int i = 1; i < argc; ++i)
        if (!parseFlag(o, argc, argv, i)) {
            std::fprintf(stderr, "%s", kUsage);
            return 2;
        }
    setLogLevel(LogLevel::Quiet);
    return run(o);
}

}  // namespace

int main(int argc, char** argv) {
    return bench::guardedMain("bench-synth_sweep", parseAndRun, argc, argv);
}
