#include "export/image_set.h"

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/image.h"
#include "core/log.h"
#include "export/interrupt.h"
#include "export/zip_writer.h"

#include <OpenImageIO/imageio.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <cstdio>
#include <map>

namespace btf {
namespace {

constexpr double kDegreesPerRadian = 57.29577951308232;

// A folder beside the output that is removed with everything in it unless it was renamed
// onto the output. Named as core/atomic_file.h names temporaries, so the next export to the
// same output removes those a killed one left.
class TempFolder {
public:
    explicit TempFolder(const std::filesystem::path& target) {
        removeStaleTemporaries(target);
        path_ = temporaryPathFor(target);
        std::error_code ec;
        if (!std::filesystem::create_directory(path_, ec))
            throw Error("cannot write " + target.string() + ": cannot create " + path_.string());
    }
    ~TempFolder() {
        std::error_code ec;
        if (!renamed_) std::filesystem::remove_all(path_, ec);
    }
    TempFolder(const TempFolder&) = delete;
    TempFolder& operator=(const TempFolder&) = delete;
    const std::filesystem::path& path() const { return path_; }
    void renameTo(const std::filesystem::path& target) {
        std::error_code ec;
        std::filesystem::rename(path_, target, ec);
        if (ec) throw Error("cannot write " + target.string() + ": " + ec.message());
        renamed_ = true;
    }

private:
    std::filesystem::path path_;
    bool renamed_ = false;
};

bool isZip(const std::filesystem::path& out) {
    std::string ext = out.extension().string();
    for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
    return ext == ".zip";
}

void requireNewOutput(const std::filesystem::path& out) {
    const auto dir = out.has_parent_path() ? out.parent_path() : ".";
    if (!std::filesystem::is_directory(dir))
        throw Error("-o " + out.string() + ": folder " + dir.string() + " does not exist");
    if (isZip(out)) return;  // replaced atomically
    if (std::filesystem::exists(out) &&
        !(std::filesystem::is_directory(out) && std::filesystem::is_empty(out)))
        throw Error("-o " + out.string() + ": exists (btf-export writes a new folder)");
}

std::vector<std::string> allNames(const ExportSource& source, const ImageSetOptions& options) {
    const int n = source.directionCount();
    std::vector<std::string> names;
    std::map<std::string, int> seen;
    for (int view = 0; view < n; ++view)
        for (int light = 0; light < n; ++light) {
            names.push_back(imageSetName(options, source.directions[size_t(view)],
                                         source.directions[size_t(light)]));
            const auto [it, fresh] = seen.emplace(names.back(), view * n + light);
            if (!fresh)
                throw Error("the direction set has two directions that round to one name (" +
                            names.back() + "): the image-set formats name whole degrees");
        }
    return names;
}

void writeOne(const std::filesystem::path& path, const float* rgb, int r,
              const ImageSetOptions& options) {
    auto out = OIIO::ImageOutput::create(path.string());
    if (!out) throw Error("cannot write " + path.string() + ": " + OIIO::geterror());
    const bool exr = options.type == ImageFileType::Exr;
    OIIO::ImageSpec spec(r, r, 3, exr ? OIIO::TypeDesc::FLOAT : OIIO::TypeDesc::UINT8);
    if (exr) spec.attribute("compression", "zip");
    if (options.type == ImageFileType::Jpeg) {
        spec.attribute("Compression", "jpeg:" + std::to_string(options.jpeg_quality));
        spec.attribute("jpeg:subsampling", "4:4:4");
    }
    if (!out->open(path.string(), spec))
        throw Error("cannot write " + path.string() + ": " + out->geterror());
    bool ok;
    if (exr) {
        ok = out->write_image(OIIO::TypeDesc::FLOAT, rgb);
    } else {
        std::vector<uint8_t> codes(size_t(r) * r * 3);
        for (size_t i = 0; i < codes.size(); ++i) codes[i] = srgbCode(rgb[i]);
        ok = out->write_image(OIIO::TypeDesc::UINT8, codes.data());
    }
    if (!ok || !out->close()) throw Error("cannot write " + path.string() + ": " + out->geterror());
}

// Writes every image under `root`, views in parallel, a progress line per view.
void writeAll(const ExportSource& source, const ImageSetOptions& options,
              const std::vector<std::string>& names, const std::filesystem::path& root) {
    const int n = source.directionCount();
    for (const std::string& name : names) {
        const auto folder = (root / name).parent_path();
        std::error_code ec;
        std::filesystem::create_directories(folder, ec);
        if (ec) throw Error("cannot create " + folder.string() + ": " + ec.message());
    }
    Progress progress("export", size_t(n));
    tbb::parallel_for(0, n, [&](int view) {
        for (int light = 0; light < n; ++light) {
            checkExportInterrupt();
            writeOne(root / names[size_t(view * n + light)], source.btf.image(view, light),
                     source.resolution(), options);
        }
        progress.advance();
    });
}

uint64_t folderBytes(const std::filesystem::path& root, const std::vector<std::string>& names) {
    uint64_t bytes = 0;
    for (const std::string& name : names) bytes += std::filesystem::file_size(root / name);
    return bytes;
}

// Whole degrees, halves away from zero (UBO2014's 23.5 degree ring is 024): the float
// radians are first rounded to a thousandth of a degree, so 23.5 does not come out 23.4999.
long wholeDegrees(float radians) {
    const double degrees = std::round(double(radians) * kDegreesPerRadian * 1000.0) / 1000.0;
    return std::lround(degrees);
}

}  // namespace

int nameDegreesTheta(const ExportDirection& d) {
    return int(wholeDegrees(d.theta));
}

int nameDegreesPhi(const ExportDirection& d) {
    return int(((wholeDegrees(d.phi) % 360) + 360) % 360);
}

std::string imageSetName(const ImageSetOptions& options, const ExportDirection& view,
                         const ExportDirection& light) {
    const int tl = nameDegreesTheta(light), pl = nameDegreesPhi(light);
    const int tv = nameDegreesTheta(view), pv = nameDegreesPhi(view);
    char name[96];
    if (options.format == ImageSetFormat::Ubo2003) {
        std::snprintf(name, sizeof(name), "tl%03d pl%03d tv%03d pv%03d.jpg", tl, pl, tv, pv);
    } else {
        const char* ext = options.type == ImageFileType::Exr ? "exr" : "png";
        std::snprintf(name, sizeof(name), "tv%03d_pv%03d/tl%03d_pl%03d_tv%03d_pv%03d.%s", tv, pv,
                      tl, pl, tv, pv, ext);
    }
    return name;
}

uint8_t srgbCode(float linear) {
    // srgbEncode clamps to [0, 1]; + 0.5 and truncation round to nearest.
    return uint8_t(srgbEncode(linear) * 255.0f + 0.5f);
}

ImageSetResult writeImageSet(const ExportSource& source, const ImageSetOptions& options,
                             const std::filesystem::path& out) {
    const Timer timer;
    const bool jpeg = options.type == ImageFileType::Jpeg;
    if ((options.format == ImageSetFormat::Ubo2003) != jpeg)
        throw Error(jpeg ? "JPEG images are UBO2003's" : "UBO2003 images are JPEGs");
    if (options.jpeg_quality < 1 || options.jpeg_quality > 100)
        throw Error("--jpeg-quality " + std::to_string(options.jpeg_quality) + ": 1 to 100");
    requireNewOutput(out);
    const std::vector<std::string> names = allNames(source, options);
    TempFolder temp(out);
    writeAll(source, options, names, temp.path());
    checkExportInterrupt();
    ImageSetResult result;
    result.files = names.size();
    if (isZip(out)) {
        writeZip(out, temp.path(), names);
        result.bytes = std::filesystem::file_size(out);
    } else {
        result.bytes = folderBytes(temp.path(), names);
        temp.renameTo(out);
    }
    result.seconds = timer.seconds();
    return result;
}

}  // namespace btf
