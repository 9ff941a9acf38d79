#include "export/export_source.h"

#include "core/directions.h"
#include "core/error.h"
#include "core/log.h"
#include "core/package.h"
#include "synth/raw_io.h"

#include <OpenImageIO/imageio.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cstring>

namespace btf {
namespace {

// The one place the exported directions come from: the set the raw BTF or package carries.
std::vector<ExportDirection> exportDirections(const DirectionSet& set) {
    std::vector<ExportDirection> out;
    for (const Direction& d : set.directions()) out.push_back({d.theta, d.phi});
    return out;
}

ExportInput sniffInput(const std::filesystem::path& path) {
    if (!std::filesystem::exists(path)) throw Error(path.string() + ": file not found");
    auto in = OIIO::ImageInput::open(path.string());
    if (!in) {
        std::string why = OIIO::geterror();
        std::replace(why.begin(), why.end(), '\n', ' ');
        throw Error(path.string() + ": neither a package nor a raw BTF (" + why + ")");
    }
    const OIIO::ImageSpec& spec = in->spec();
    if (spec.get_string_attribute("btf:format") == "raw-btf") return ExportInput::Raw;
    if (spec.find_attribute("btf:format_version")) return ExportInput::Package;
    throw Error(path.string() +
                ": neither a package nor a raw BTF (no btf:format_version or btf:format)");
}

void reconstructAll(const Package& package, RawBtf& out) {
    const int n = out.count();
    Progress progress("reconstruct", size_t(n));
    const PackageReconstruction reconstruction(package, 0);
    tbb::parallel_for(0, n, [&](int view) {
        for (int light = 0; light < n; ++light) {
            const Image image = reconstruction.image(view, light);
            std::memcpy(out.image(view, light), image.data.data(),
                        image.data.size() * sizeof(float));
        }
        progress.advance();
    });
    std::fill(out.mask.begin(), out.mask.end(), 1.0f);
}

}  // namespace

ExportSource loadExportSource(const std::filesystem::path& path) {
    ExportSource source;
    source.input = sniffInput(path);
    if (source.input == ExportInput::Raw) {
        RawBtfInfo info;
        source.btf = readRawBtf(path, &info);
        source.scene_json = info.scene_json;
    } else {
        const Package package = readPackage(path);
        source.btf = RawBtf(package.info.resolution, package.info.directionSet());
        source.scene_json = package.info.scene_json;
        reconstructAll(package, source.btf);
    }
    source.directions = exportDirections(source.btf.directions);
    return source;
}

}  // namespace btf
