// readImage and writeImage: the image files of core/image.h, through OpenImageIO. Kept apart
// from core/image.cpp because btf-synth links OpenImageIO only through its file I/O module
// (synth/file_io.h), which builds this file a second time.
#include "core/image.h"

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/exr_header_check.h"
#include "core/limits.h"
#include "core/pixel_read.h"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cctype>
#include <cmath>

namespace btf {

namespace {

// OIIO error text can span lines; an Error is one line.
std::string oneLine(std::string text) {
    std::replace(text.begin(), text.end(), '\n', ' ');
    while (!text.empty() && text.back() == ' ') text.pop_back();
    return text;
}

// Sizes from the header, before allocating for them: every image the project reads has sides
// within kImageSide and at most 16 channels (Texture::rgba), and none can decode to more than
// its file justifies (core/limits.h).
void checkDeclaredSize(const OIIO::ImageSpec& spec, const std::filesystem::path& path) {
    const std::string size = std::to_string(spec.width) + "x" + std::to_string(spec.height) +
                             " with " + std::to_string(spec.nchannels) + " channels";
    if (!kImageSide.admits(spec.width) || !kImageSide.admits(spec.height) || spec.nchannels < 1 ||
        spec.nchannels > 16)
        throw Error("cannot read image " + path.string() + ": it is " + size +
                    "; sides must be in " + rangeText(kImageSide) + " and channels in [1, 16]");
    std::error_code ec;
    const double bytes =
        double(spec.width) * spec.height * spec.nchannels * double(spec.format.size());
    if (!fileCanHold(bytes, double(std::filesystem::file_size(path, ec))))
        throw Error("cannot read image " + path.string() + ": its header says " + size +
                    ", more than the file's size can hold (truncated or corrupt?)");
}

}  // namespace

Image readImage(const std::filesystem::path& path) {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) throw Error("image file not found: " + path.string());
    // A FIFO would block the open, a device or folder read forever or fail obscurely.
    if (!std::filesystem::is_regular_file(path, ec))
        throw Error("cannot read image " + path.string() + ": not a regular file");
    // Alpha is data here (Oren-Nayar sigma, shininess), not coverage: ask OIIO not to
    // premultiply the colour of unassociated-alpha formats (PNG, TIFF) by it on reading.
    checkExrHeaders(path, "cannot read image " + path.string());
    OIIO::ImageSpec config;
    config.attribute("oiio:UnassociatedAlpha", 1);
    auto in = OIIO::ImageInput::open(path.string(), &config);
    if (!in) throw Error("cannot read image " + path.string() + ": " + oneLine(OIIO::geterror()));
    const OIIO::ImageSpec& spec = in->spec();
    checkDeclaredSize(spec, path);
    Image image(spec.width, spec.height, spec.nchannels);
    // OIIO converts any stored format to float; integer formats map to [0, 1].
    if (!readPixels(*in, 0, OIIO::TypeDesc::FLOAT, image.data.data())) {
        throw Error("cannot read image " + path.string() + ": " + oneLine(in->geterror()));
    }
    in->close();
    return image;
}

void writeImage(const std::filesystem::path& path, const Image& image) {
    if (image.empty()) throw Error("refusing to write an empty image to " + path.string());
    AtomicFile file(path);
    auto out = OIIO::ImageOutput::create(path.string());
    if (!out) throw Error("cannot write " + path.string() + ": " + oneLine(OIIO::geterror()));
    std::string ext = path.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return char(std::tolower(c)); });
    const bool low_dynamic_range = ext == ".png" || ext == ".jpg" || ext == ".jpeg";
    OIIO::ImageSpec spec(image.width, image.height, image.channels,
                         low_dynamic_range ? OIIO::TypeDesc::UINT8 : OIIO::TypeDesc::FLOAT);
    // The alpha channel is data: without this, OIIO's PNG writer divides colour by it.
    spec.attribute("oiio:UnassociatedAlpha", 1);
    if (!out->open(file.tempPath().string(), spec))
        throw Error("cannot write " + path.string() + ": " + oneLine(out->geterror()));
    bool ok;
    if (low_dynamic_range) {
        // Clamp before OIIO's conversion so NaN-free out-of-range values do not wrap.
        std::vector<float> clamped(image.data.size());
        std::transform(image.data.begin(), image.data.end(), clamped.begin(),
                       [](float x) { return std::isfinite(x) ? std::clamp(x, 0.0f, 1.0f) : 0.0f; });
        ok = out->write_image(OIIO::TypeDesc::FLOAT, clamped.data());
    } else {
        ok = out->write_image(OIIO::TypeDesc::FLOAT, image.data.data());
    }
    if (!ok || !out->close())
        throw Error("cannot write " + path.string() + ": " + oneLine(out->geterror()));
    out.reset();
    checkExrWritten(file.tempPath(), "cannot write " + path.string());
    file.commit();
}

}  // namespace btf
