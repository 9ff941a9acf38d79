#include "synth/stage2.h"

#include "core/error.h"
#include "core/log.h"
#include "core/names.h"
#include "core/package.h"
#include "core/package_surface.h"
#include "synth/compress.h"
#include "synth/pack.h"
#include "synth/process_memory.h"
#include "synth/raw_io.h"

#include <tbb/task_group.h>

#include <string>

namespace btf {
namespace {

struct Stage2Seconds {
    double compress = 0, relief_map = 0, pack = 0, write = 0;
};

// What the package holds: its parts' sizes as uploaded, the file's and the raw BTF's sizes,
// the components kept and the settings; the steps' seconds and the memory.
nlohmann::json packageStats(const Package& pkg, const std::filesystem::path& package,
                            size_t raw_bytes, const Stage2Seconds& seconds, const Timer& total,
                            double rss_at_start) {
    nlohmann::json stats;
    nlohmann::json sizes = nlohmann::json::object();
    size_t total_bytes = 0;
    for (const auto& [name, bytes] : packagePartBytes(pkg)) {
        sizes[name] = bytes;
        total_bytes += bytes;
    }
    sizes["total"] = total_bytes;
    stats["texture_bytes"] = sizes;
    std::error_code ec;
    stats["package_file_bytes"] = double(std::filesystem::file_size(package, ec));
    stats["raw_bytes"] = raw_bytes;
    stats["components"] = {{"requested", pkg.info.requested_components},
                           {"slots", pkg.info.components},
                           {"per_level", pkg.info.level_components}};
    stats["border"] = borderName(pkg.info.border, pkg.info.impute_passes);
    stats["mean"] = toString(pkg.info.mean);
    stats["seconds"] = {{"compress", seconds.compress},
                        {"relief_map", seconds.relief_map},
                        {"pack", seconds.pack},
                        {"write", seconds.write},
                        {"total", total.seconds()}};
    // Peak of the whole process so far (the tracer's included), and the resident size when
    // this stage began, so that the stage's own share shows: peak - at start when the peak
    // is this stage's.
    const double peak = double(peakResidentBytes());
    stats["peak_rss_bytes"] = peak;
    stats["rss_at_start_bytes"] = rss_at_start;
    stats["peak_rss_over_raw"] = peak / double(raw_bytes);
    return stats;
}

}  // namespace

namespace {

nlohmann::json stage2(const RawBtf& raw, const Scene& scene, const std::filesystem::path& package,
                      const Stage2Options& options, RawBtf* consume) {
    Timer total;
    const size_t raw_bytes = (raw.rgb.size() + raw.mask.size()) * sizeof(float);
    const double rss_at_start = double(currentResidentBytes());
    CompressStats compress_stats;
    const bool in_place = consume && !options.measure_errors;
    // The relief map (cone ratios: seconds at 512^2) and the package's other parts from the
    // scene alone do not depend on the BTF: build them beside the PCA, whose solves leave a
    // core idle at their serial steps; the relief build's scratch (64 B per height sample)
    // sits on stage 2's peak (synth/memory_model.h counts it).
    Package surface;
    Stage2Seconds seconds;
    const auto buildSurface = [&] {
        Timer relief_timer;
        const Image relief = packageReliefMap(scene);
        seconds.relief_map = relief_timer.seconds();
        surface = packSurface(scene, &relief);
    };
    tbb::task_group side;
    side.run(buildSurface);
    Timer compress_timer;
    CompressedBtf btf;
    try {
        btf = in_place
                  ? compressConsumingRaw(*consume, scene.btf)
                  : compressBtf(raw, scene.btf, options.measure_errors ? &compress_stats : nullptr);
    } catch (...) {
        side.wait();  // never leave the task running on a dead frame
        throw;
    }
    seconds.compress = compress_timer.seconds();
    side.wait();  // rethrows the surface parts' error, if any
    Timer pack_timer;
    Package pkg = packBtf(btf, scene, std::move(surface));
    pkg.info.content_hash = options.content_hash;
    seconds.pack = pack_timer.seconds();
    Timer write_timer;
    writePackage(package, pkg);
    seconds.write = write_timer.seconds();

    nlohmann::json stats = packageStats(pkg, package, raw_bytes, seconds, total, rss_at_start);
    if (options.measure_errors) stats["compress"] = compress_stats.toJson();
    logInfo("stage 2: " + std::to_string(total.seconds()) + " s, package " + package.string());
    return stats;
}

}  // namespace

nlohmann::json runStage2(const RawBtf& raw, const Scene& scene,
                         const std::filesystem::path& package, const Stage2Options& options) {
    return stage2(raw, scene, package, options, nullptr);
}

nlohmann::json runStage2Consuming(RawBtf& raw, const Scene& scene,
                                  const std::filesystem::path& package,
                                  const Stage2Options& options) {
    return stage2(raw, scene, package, options, &raw);
}

nlohmann::json runStage2FromRaw(const std::filesystem::path& raw_file, const Scene& scene,
                                const std::filesystem::path& package,
                                const Stage2Options& options) {
    Timer read_timer;
    RawBtf raw = readRawBtf(raw_file);
    const double seconds_read = read_timer.seconds();
    if (raw.resolution != scene.btf.resolution)
        throw Error("raw BTF " + raw_file.string() + " has resolution " +
                    std::to_string(raw.resolution) + " but the scene's btf.resolution is " +
                    std::to_string(scene.btf.resolution) +
                    " (pass the same --set btf.resolution as for --raw-out)");
    nlohmann::json stats = runStage2Consuming(raw, scene, package, options);
    stats["seconds"]["read_raw"] = seconds_read;
    return stats;
}

}  // namespace btf
