// Package storage side by side (README, "Package file"): the default scene synthesized with
// btf.storage = float and = compact, and for each
//  - GPU texture bytes as runtime/textures.h uploads them (mip chains included), beside the
//    thesis's table 5.3 total;
//  - the package file's bytes;
//  - accuracy: the RGB MSE of the package's own reconstruction against the raw BTF it was
//    compressed from (synth/pack.h packageRgbMse; the compact one also against the float
//    scene's raw BTF, which adds the rounding of the height and colour maps), btf-check's
//    median PSNR away from grazing views, and the filtering target (bench-gl_filtering: the
//    BTF's error over mipmapped relief's at lod >= 2);
//  - reading + uploading time as btf-view loads a package (readPackage in PackageForm::Stored,
//    then PackageTextures), both packages in one run, interleaved: the first load in a fresh
//    process (--processes child processes per package, median) and repeated loads in this one
//    (median of --repeats); beside them the compact package read as values (PackageForm::
//    Values, what CPU reconstruction reads), and reading only the surface parts (what relief
//    rendering reads).
//
//   bench-gl_package [--scene S.json] [--set KEY=VALUE]... [--repeats N] [--processes N]
//                    [--no-checks] [--threads N] [-o DIR]
//                    [--packages FLOAT.btf.exr,COMPACT.btf.exr]
//
// --packages measures bytes and load times of two existing packages (no synthesis, no
// accuracy figures). --load-once FILE (internal) loads FILE once and prints its seconds.
// Writes DIR/package.json (default DIR: out/bench-package) with the packages beside it;
// btf-check and bench-gl_filtering run as the programs next to this one.
#include "bench/bench_util.h"
#include "core/log.h"
#include "core/package.h"
#include "core/package_surface.h"
#include "core/scene.h"
#include "runtime/gl_context.h"
#include "runtime/textures.h"
#include "synth/compress.h"
#include "synth/pack.h"
#include "synth/trace.h"

#include <glad/gl.h>
#include <sys/resource.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

using namespace btf;
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr size_t kThesisGpuBytes = 11094276;  // thesis table 5.3, 16/4/4 at 512^2

struct Args {
    fs::path scene = fs::path(BTF_SOURCE_DIR) / "scenes" / "stones.json";
    std::vector<std::string> sets;
    int repeats = 5;
    int processes = 5;
    std::string load_once;  // --load-once FILE: the child process of firstLoads
    bool checks = true;
    int threads = 0;
    fs::path out = fs::path(BTF_SOURCE_DIR) / "out" / "bench-package";
    std::vector<std::string> packages;  // --packages FLOAT,COMPACT: no synthesis, loads only
};

Args parseArgs(int argc, char** argv) {
    Args a;
    for (int i = 1; i < argc; ++i) {
        const std::string flag = argv[i];
        const auto value = [&]() -> std::string {
            if (i + 1 >= argc) throw Error(flag + " needs a value");
            return argv[++i];
        };
        if (flag == "--scene")
            a.scene = value();
        else if (flag == "--set")
            a.sets.push_back(value());
        else if (flag == "--repeats")
            a.repeats = bench::parseCount(value(), flag, 1, 1000);
        else if (flag == "--processes")
            a.processes = bench::parseCount(value(), flag, 1, 100);
        else if (flag == "--load-once")
            a.load_once = value();
        else if (flag == "--no-checks")
            a.checks = false;
        else if (flag == "--threads")
            a.threads = bench::parseCount(value(), flag, 1, 4096);
        else if (flag == "-o")
            a.out = value();
        else if (flag == "--packages")
            a.packages = bench::split(value(), ',');
        else
            throw Error("unknown flag '" + flag +
                        "' (usage: bench-gl_package [--scene S] [--set K=V]... [--repeats N] "
                        "[--processes N] [--no-checks] [--threads N] [-o DIR] "
                        "[--packages F,C])");
    }
    if (!a.packages.empty() && a.packages.size() != 2)
        throw Error("--packages: expected FLOAT.btf.exr,COMPACT.btf.exr");
    return a;
}

struct Variant {
    std::string storage;  // "float" or "compact"
    fs::path file;
    Scene scene;
    RawBtf raw;
    double rgb_mse = 0.0;
    double rgb_mse_vs_float_raw = 0.0;
    size_t gpu_bytes = 0;
    json textures;
    std::vector<double> read, upload, surface_read;  // wall seconds
    std::vector<double> load_cpu;                    // read + upload, CPU seconds of every thread
    std::vector<double> first_load;                  // read + upload, one fresh process each
    std::vector<double> first_read;                  // the read of first_load
    std::vector<double> first_cpu;                   // first_load in CPU seconds
    std::vector<double> values_load;  // read as values (PackageForm::Values) + upload
    json check, filtering;
};

std::vector<std::string> withStorage(const Args& a, const std::string& storage) {
    std::vector<std::string> sets = a.sets;
    sets.push_back("btf.storage=" + storage);
    return sets;
}

// Trace, compress, pack, write; the package's reconstruction error against its raw BTF.
void synthesize(const Args& a, Variant& v) {
    v.scene = loadScene(a.scene, withStorage(a, v.storage));
    Timer timer;
    v.raw = traceBtf(v.scene, {false, {}, nullptr});
    const CompressedBtf btf = compressBtf(v.raw, v.scene.btf);
    const Image relief = packageReliefMap(v.scene);
    const Package package = packBtf(btf, v.scene, &relief);
    v.file = a.out / (v.storage + ".btf.exr");
    writePackage(v.file, package);
    v.rgb_mse = packageRgbMse(readPackage(v.file), v.raw);
    std::fprintf(stderr, "%s: synthesized in %.1f s, RGB MSE %.6g\n", v.storage.c_str(),
                 timer.seconds(), v.rgb_mse);
}

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0.0 : v[v.size() / 2];
}

// User + system seconds of this process, every thread (OpenEXR's decoders, llvmpipe's).
double cpuSeconds() {
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    return double(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
           1e-6 * double(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
}

struct Load {
    double read = 0, upload = 0, cpu = 0;  // wall, wall, CPU seconds of read + upload
};

// Reads `file` in `form` and uploads it, timed.
Load loadOnce(const fs::path& file, PackageForm form, Variant* v) {
    const double cpu = cpuSeconds();
    Timer timer;
    const Package package = readPackage(file, PackageParts::All, form);
    const double read = timer.seconds();
    timer.reset();
    const PackageTextures textures(package);
    glFinish();
    const double upload = timer.seconds();
    const double used = cpuSeconds() - cpu;
    if (v) {
        v->gpu_bytes = textures.totalBytes();
        v->textures = textureJson(textures.textures());
    }
    return {read, upload, used};
}

// Repeated loads as btf-view loads (stored form), the variants interleaved round by round so
// drift hits both alike; the same read as values, and the surface parts only.
void measureLoads(const Args& a, std::vector<Variant>& variants) {
    GlContext context(false);
    for (int round = 0; round < a.repeats; ++round)
        for (Variant& v : variants) {
            const Load load = loadOnce(v.file, PackageForm::Stored, &v);
            v.read.push_back(load.read);
            v.upload.push_back(load.upload);
            v.load_cpu.push_back(load.cpu);
            const Load values = loadOnce(v.file, PackageForm::Values, nullptr);
            v.values_load.push_back(values.read + values.upload);
            Timer timer;
            const Package surface = readPackage(v.file, PackageParts::Surface, PackageForm::Stored);
            v.surface_read.push_back(timer.seconds());
        }
}

// The child of firstLoads: a GL context, then one load of the file, timed; prints the seconds.
int loadOnceMain(const Args& a) {
    GlContext context(false);
    const Load load = loadOnce(a.load_once, PackageForm::Stored, nullptr);
    std::printf("%.9f %.9f %.9f\n", load.read, load.upload, load.cpu);
    return 0;
}

// The first load in a fresh process (what btf-view does: it opens one package), alternating
// the variants, one child process per load.
void firstLoads(const Args& a, std::vector<Variant>& variants) {
    const fs::path self = fs::canonical("/proc/self/exe");
    for (int n = 0; n < a.processes; ++n)
        for (Variant& v : variants) {
            const std::string command = self.string() + " --load-once " + v.file.string();
            FILE* pipe = popen(command.c_str(), "r");
            double read = 0.0, upload = 0.0, cpu = 0.0;
            const bool ok = pipe && std::fscanf(pipe, "%lf %lf %lf", &read, &upload, &cpu) == 3;
            if (!pipe || pclose(pipe) != 0 || !ok)
                throw Error("bench-gl_package: the load of " + v.file.string() +
                            " in a child process failed");
            v.first_read.push_back(read);
            v.first_load.push_back(read + upload);
            v.first_cpu.push_back(cpu);
        }
}

// Runs one program of the build's bin folder; its JSON output file, or null when it failed.
json runProgram(const fs::path& bin, const std::string& args, const fs::path& result) {
    const std::string command = (bin / args).string() + " > /dev/null 2>&1";
    if (std::system(command.c_str()) != 0 || !fs::exists(result)) return nullptr;
    std::ifstream in(result);
    return json::parse(in, nullptr, false);
}

std::string setFlags(const Args& a, const std::string& storage) {
    std::string flags;
    for (const std::string& s : withStorage(a, storage)) flags += " --set " + s;
    return flags;
}

void runChecks(const Args& a, const fs::path& bin, Variant& v) {
    const fs::path check_dir = a.out / ("check_" + v.storage);
    const json check = runProgram(
        bin,
        "btf-check " + a.scene.string() + setFlags(a, v.storage) + " -q -o " + check_dir.string(),
        check_dir / "check.json");
    if (check.is_object()) v.check = check["overall"]["away_from_grazing"]["median_psnr_db"];
    const fs::path filter_dir = a.out / ("filtering_" + v.storage);
    const json filtering =
        runProgram(bin,
                   "bench-gl_filtering " + a.scene.string() + setFlags(a, v.storage) +
                       " --package " + v.file.string() + " -q -o " + filter_dir.string(),
                   filter_dir / "filtering.json");
    if (!filtering.is_object()) return;
    v.filtering = json::object();
    for (const json& s : filtering["summary"])
        v.filtering["lod " + std::to_string(s["lod"].get<int>())] = s["btf_to_mipmap"];
}

json variantJson(const Variant& v) {
    return {{"storage", v.storage},
            {"file", v.file.string()},
            {"file_bytes", fs::file_size(v.file)},
            {"gpu_bytes", v.gpu_bytes},
            {"gpu_textures", v.textures},
            {"rgb_mse", v.rgb_mse},
            {"rgb_mse_against_float_raw", v.rgb_mse_vs_float_raw},
            {"check_median_psnr_db", v.check},
            {"filtering_btf_to_mipmap", v.filtering},
            {"read_seconds", median(v.read)},
            {"upload_seconds", median(v.upload)},
            {"load_seconds", median(v.read) + median(v.upload)},
            {"first_load_seconds", median(v.first_load)},
            {"first_read_seconds", median(v.first_read)},
            {"first_load_cpu_seconds", median(v.first_cpu)},
            {"load_cpu_seconds", median(v.load_cpu)},
            {"values_load_seconds", median(v.values_load)},
            {"surface_read_seconds", median(v.surface_read)}};
}

void printTable(const std::vector<Variant>& variants) {
    const Variant& f = variants[0];
    const Variant& c = variants[1];
    const auto row = [](const char* what, const std::string& a, const std::string& b,
                        const std::string& note) {
        std::printf("%-34s %16s %16s  %s\n", what, a.c_str(), b.c_str(), note.c_str());
    };
    const auto num = [](double x, const char* format) {
        char text[64];
        std::snprintf(text, sizeof(text), format, x);
        return std::string(text);
    };
    row("", "float", "compact", "");
    row("GPU texture bytes (mips included)", std::to_string(f.gpu_bytes),
        std::to_string(c.gpu_bytes), "thesis " + std::to_string(kThesisGpuBytes));
    row("package file bytes", std::to_string(fs::file_size(f.file)),
        std::to_string(fs::file_size(c.file)), "");
    row("RGB MSE vs its raw BTF", num(f.rgb_mse, "%.6g"), num(c.rgb_mse, "%.6g"),
        "ratio " + num(c.rgb_mse / f.rgb_mse, "%.4f"));
    row("RGB MSE vs the float raw BTF", num(f.rgb_mse, "%.6g"), num(c.rgb_mse_vs_float_raw, "%.6g"),
        "ratio " + num(c.rgb_mse_vs_float_raw / f.rgb_mse, "%.4f"));
    row("btf-check median PSNR [dB]", f.check.dump(), c.check.dump(), "");
    row("filtering BTF / mipmapped relief", f.filtering.dump(), c.filtering.dump(), "");
    const double ff = median(f.first_load), fc = median(c.first_load);
    row("first load, fresh process [s]", num(ff, "%.4f"), num(fc, "%.4f"),
        "ratio " + num(fc / ff, "%.3f") + " (target <= 0.5)");
    row("  read [s]", num(median(f.first_read), "%.4f"), num(median(c.first_read), "%.4f"), "");
    row("  CPU, all threads [s]", num(median(f.first_cpu), "%.4f"),
        num(median(c.first_cpu), "%.4f"),
        "ratio " + num(median(c.first_cpu) / median(f.first_cpu), "%.3f") + " (target <= 0.5)");
    const double lf = median(f.read) + median(f.upload), lc = median(c.read) + median(c.upload);
    row("read + upload, repeated [s]", num(lf, "%.4f"), num(lc, "%.4f"),
        "ratio " + num(lc / lf, "%.3f") + " (target <= 0.5)");
    row("  read [s]", num(median(f.read), "%.4f"), num(median(c.read), "%.4f"), "");
    row("  upload [s]", num(median(f.upload), "%.4f"), num(median(c.upload), "%.4f"), "");
    row("  CPU, all threads [s]", num(median(f.load_cpu), "%.4f"), num(median(c.load_cpu), "%.4f"),
        "ratio " + num(median(c.load_cpu) / median(f.load_cpu), "%.3f") + " (target <= 0.5)");
    row("read as values + upload [s]", num(median(f.values_load), "%.4f"),
        num(median(c.values_load), "%.4f"),
        "ratio " + num(median(c.values_load) / median(f.values_load), "%.3f"));
    row("read surface parts only [s]", num(median(f.surface_read), "%.4f"),
        num(median(c.surface_read), "%.4f"), "");
}

int run(int argc, char** argv) {
    const Args a = parseArgs(argc, argv);
    if (!a.load_once.empty()) return loadOnceMain(a);
    const auto threads = bench::limitThreads(a.threads);
    fs::create_directories(a.out);
    std::vector<Variant> variants(2);
    variants[0].storage = "float";
    variants[1].storage = "compact";
    if (a.packages.empty()) {
        for (Variant& v : variants) synthesize(a, v);
        variants[1].rgb_mse_vs_float_raw =
            packageRgbMse(readPackage(variants[1].file), variants[0].raw);
        variants[0].rgb_mse_vs_float_raw = variants[0].rgb_mse;
        for (Variant& v : variants) v.raw = RawBtf();  // not needed further
    } else {
        for (int n = 0; n < 2; ++n) variants[size_t(n)].file = a.packages[size_t(n)];
    }
    firstLoads(a, variants);
    measureLoads(a, variants);
    if (a.checks && a.packages.empty()) {
        const fs::path bin = fs::canonical("/proc/self/exe").parent_path();
        for (Variant& v : variants) runChecks(a, bin, v);
    }
    printTable(variants);
    json out = {{"command", "bench-gl_package"},
                {"scene", a.scene.string()},
                {"repeats", a.repeats},
                {"processes", a.processes},
                {"load_target_ratio", 0.5},
                {"thesis_gpu_bytes", kThesisGpuBytes},
                {"variants", {variantJson(variants[0]), variantJson(variants[1])}}};
    bench::writeJson(out, (a.out / "package.json").string(), 2);
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    return bench::guardedMain("bench-gl_package", run, argc, argv);
}
