#include "core/image.h"

#include "core/error.h"

#include <algorithm>
#include <cctype>
#include <cmath>

namespace btf {

float srgbEncode(float linear) {
    const float x = std::isfinite(linear) ? std::clamp(linear, 0.0f, 1.0f) : 0.0f;
    return x <= 0.0031308f ? 12.92f * x : 1.055f * std::pow(x, 1.0f / 2.4f) - 0.055f;
}

Image srgbEncoded(const Image& linear) {
    Image out = linear;
    const int colour = linear.channels == 2 || linear.channels == 4 ? linear.channels - 1
                                                                    : std::min(linear.channels, 3);
    for (size_t t = 0; t < out.texelCount(); ++t)
        for (int c = 0; c < colour; ++c) {
            float& x = out.data[t * size_t(out.channels) + size_t(c)];
            x = srgbEncode(x);
        }
    return out;
}

void writeRadianceImage(const std::filesystem::path& path, const Image& image) {
    std::string ext = path.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return char(std::tolower(c)); });
    const bool display = ext == ".png" || ext == ".jpg" || ext == ".jpeg";
    writeImage(path, display ? srgbEncoded(image) : image);
}

long findNonFinite(const Image& image) {
    for (size_t i = 0; i < image.data.size(); ++i)
        if (!std::isfinite(image.data[i])) return long(i);
    return -1;
}

void requireRgba(const Image& image, const std::string& what) {
    if (image.channels != 4 || image.width < 1 || image.height < 1)
        throw Error(what + " image is not a non-empty RGBA image");
}

}  // namespace btf
