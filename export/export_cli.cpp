#include "export/export_cli.h"

#include "core/atomic_file.h"
#include "core/command_line.h"
#include "core/error.h"
#include "core/log.h"
#include "export/bonn_export.h"
#include "export/image_set.h"
#include "export/interrupt.h"

#include <tbb/global_control.h>
#include <nlohmann/json.hpp>

#include <memory>

namespace btf {
namespace {

using nlohmann::json;

struct Arguments {
    std::string input;
    std::string format;
    std::string output;
    std::string type;
    int jpeg_quality = 95;
    int components = 16;
    std::string precision = "float";
    int threads = 0;
    std::string stats;
    std::string log_format = "text";
    bool quiet = false;
    bool verbose = false;
    // Which format-specific flags were given, to refuse those of another format.
    bool has_type = false, has_quality = false, has_components = false, has_precision = false;
};

void requireFlags(const Arguments& a) {
    if (a.format != "utia" && a.format != "ubo2003" && a.format != "bonn")
        throw Error("--format " + a.format + ": utia, ubo2003 or bonn");
    auto only = [&](bool given, const char* flag, const char* format) {
        if (given && a.format != format)
            throw Error(std::string(flag) + " applies to --format " + format + " only");
    };
    only(a.has_type, "--type", "utia");
    only(a.has_quality, "--jpeg-quality", "ubo2003");
    only(a.has_components, "--components", "bonn");
    only(a.has_precision, "--precision", "bonn");
    if (a.has_type && a.type != "png" && a.type != "exr")
        throw Error("--type " + a.type + ": png or exr");
    if (a.precision != "float" && a.precision != "half")
        throw Error("--precision " + a.precision + ": float or half");
    if (a.format == "bonn") requireOutputFolder(a.output, "-o");
}

json exportImages(const ExportSource& source, const Arguments& a) {
    ImageSetOptions options;
    options.format = a.format == "ubo2003" ? ImageSetFormat::Ubo2003 : ImageSetFormat::Utia;
    options.type = options.format == ImageSetFormat::Ubo2003 ? ImageFileType::Jpeg
                   : a.type == "exr"                         ? ImageFileType::Exr
                                                             : ImageFileType::Png;
    options.jpeg_quality = a.jpeg_quality;
    const ImageSetResult result = writeImageSet(source, options, a.output);
    logInfo("btf-export: " + std::to_string(result.files) + " images, " +
            std::to_string(result.bytes) + " bytes -> " + a.output);
    return {{"files", result.files}, {"bytes", result.bytes}, {"seconds", result.seconds}};
}

json exportBonnFile(const ExportSource& source, const Arguments& a) {
    BonnExportOptions options;
    options.components = a.components;
    options.scalar_size = a.precision == "half" ? 2 : 4;
    const BonnExport result = exportBonn(source, options);
    checkExportInterrupt();
    const Timer write_timer;
    writeBonnBtf(a.output, result.btf);
    const auto bytes = std::filesystem::file_size(a.output);
    logInfo("btf-export: components " + std::to_string(result.components[0]) + "," +
            std::to_string(result.components[1]) + "," + std::to_string(result.components[2]) +
            ", RGB mse " + std::to_string(result.rgb_mse) + ", " + std::to_string(bytes) +
            " bytes -> " + a.output);
    return {{"files", 1},
            {"bytes", bytes},
            {"seconds", result.seconds + write_timer.seconds()},
            {"bonn",
             {{"components", result.components},
              {"mse", result.mse},
              {"rgb_mse", result.rgb_mse},
              {"mse_from_eigenvalues", result.mse_from_eigenvalues},
              {"factorize_seconds", result.seconds}}}};
}

void run(const Arguments& a, json& stats) {
    requireFlags(a);
    const Timer timer;
    const ExportSource source = loadExportSource(a.input);
    stats["input_kind"] = source.input == ExportInput::Raw ? "raw" : "package";
    stats["resolution"] = source.resolution();
    stats["load_seconds"] = timer.seconds();
    checkExportInterrupt();
    const json result = a.format == "bonn" ? exportBonnFile(source, a) : exportImages(source, a);
    stats.update(result);
    stats["total_seconds"] = timer.seconds();
}

int execute(const Arguments& a) {
    std::unique_ptr<tbb::global_control> thread_limit;
    if (a.threads > 0)
        thread_limit = std::make_unique<tbb::global_control>(
            tbb::global_control::max_allowed_parallelism, size_t(a.threads));
    setLogLevel(a.quiet ? LogLevel::Quiet : a.verbose ? LogLevel::Verbose : LogLevel::Normal);
    setLogFormat(a.log_format == "json" ? LogFormat::Json : LogFormat::Text);
    json stats = {{"command", "btf-export"},
                  {"format", a.format},
                  {"input", a.input},
                  {"output", a.output},
                  {"error", nullptr}};
    int status = 0;
    try {
        run(a, stats);
    } catch (const std::exception& e) {  // btf::Error and anything a library throws
        stats["error"] = e.what();
        status = exportInterrupted() ? 130 : 1;
        logError("btf-export: " + std::string(e.what()));
    }
    if (!a.stats.empty()) {
        try {
            writeTextAtomic(a.stats, stats.dump(2) + "\n");
        } catch (const std::exception& e) {
            logError("btf-export: --stats: " + std::string(e.what()));
            status = status ? status : 1;
        }
    }
    return status;
}

}  // namespace

int runExport(int argc, char** argv) {
    installExportInterrupt();
    CLI::App app{
        "btf-export: write a package's reconstruction or a raw BTF as a UTIA or UBO2003 image "
        "set, or as Bonn's factorized .btf (DFMF)",
        "btf-export"};
    Arguments a;
    app.add_option("input", a.input, "NAME.btf.exr package or RAW.exr raw BTF")->required();
    app.add_option("--format", a.format, "utia | ubo2003 | bonn")->required();
    app.add_option("-o,--output", a.output,
                   "a new folder or NAME.zip (utia, ubo2003); NAME.btf (bonn)")
        ->required();
    auto* type =
        app.add_option("--type", a.type, "utia: png (sRGB 8-bit, default) | exr (linear float)");
    auto* quality =
        app.add_option("--jpeg-quality", a.jpeg_quality, "ubo2003: JPEG quality 1..100 (95)");
    auto* components =
        app.add_option("--components", a.components, "bonn: components per channel (16)");
    auto* precision = app.add_option("--precision", a.precision, "bonn: float (default) | half");
    app.add_option("--threads", a.threads, "worker threads (default: all cores)")
        ->check(CLI::NonNegativeNumber);
    app.add_option("--stats", a.stats, "write what was done as JSON");
    app.add_option("--log-format", a.log_format, "text | json")
        ->check(CLI::IsMember({"text", "json"}));
    app.add_flag("-q,--quiet", a.quiet, "errors only");
    app.add_flag("-v,--verbose", a.verbose, "more detail");
    if (const std::optional<int> stop = parseCommandLine(app, argc, argv, "btf-export"))
        return *stop;
    a.has_type = type->count() > 0;
    a.has_quality = quality->count() > 0;
    a.has_components = components->count() > 0;
    a.has_precision = precision->count() > 0;
    return execute(a);
}

int runExport(const std::vector<std::string>& args) {
    std::vector<std::string> storage{"btf-export"};
    storage.insert(storage.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (std::string& s : storage) argv.push_back(s.data());
    return runExport(int(argv.size()), argv.data());
}

}  // namespace btf
