// Image: a 2D array of float texels with any number of channels, and its file I/O.
//
// Row 0 is the top row of the image as files store it (for textures: the v = 1 edge).
// Texel (x, y, c) lives at data[(y * width + x) * channels + c].
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace btf {

struct Image {
    int width = 0;
    int height = 0;
    int channels = 0;
    std::vector<float> data;

    Image() = default;
    Image(int w, int h, int c, float fill = 0.0f)
        : width(w), height(h), channels(c), data(size_t(w) * size_t(h) * size_t(c), fill) {}

    bool empty() const { return data.empty(); }
    size_t texelCount() const { return size_t(width) * size_t(height); }
    float& at(int x, int y, int c = 0) { return data[(size_t(y) * width + x) * channels + c]; }
    float at(int x, int y, int c = 0) const { return data[(size_t(y) * width + x) * channels + c]; }
    float* texel(int x, int y) { return &data[(size_t(y) * width + x) * channels]; }
    const float* texel(int x, int y) const { return &data[(size_t(y) * width + x) * channels]; }
};

// Reads any format OpenImageIO reads (8/16-bit, half or float) as linear float values
// (integer formats map to [0, 1]; no colour-space conversion). Throws Error naming the file
// when it is missing or unreadable.
Image readImage(const std::filesystem::path& path);

// Writes EXR (float), PNG (8-bit, values clamped to [0, 1]) or anything OpenImageIO writes,
// chosen by extension. Atomic: written to a temporary name in the same folder and renamed,
// so an existing file is never half-overwritten. Throws Error on failure.
void writeImage(const std::filesystem::path& path, const Image& image);

// The sRGB encoding (IEC 61966-2-1) of a linear value, clamped to [0, 1].
float srgbEncode(float linear);
// A copy with the colour channels sRGB-encoded (channels 0..2; a 2- or 4-channel image's last
// channel is alpha and stays linear, a 1-channel image is grey).
Image srgbEncoded(const Image& linear);

// Writes a radiance image as the commands do (btf-view -o and --screenshot, btf-synth
// --image): EXR and other float formats linear, as is; PNG and JPEG sRGB-encoded in 8 bits,
// so they look right in any viewer.
void writeRadianceImage(const std::filesystem::path& path, const Image& image);

// First channel index of `image` holding a non-finite value, or -1. Used by loaders to
// refuse NaN/Inf texels with a clear message.
long findNonFinite(const Image& image);

// Throws Error "WHAT image is not a non-empty RGBA image" unless `image` is one.
void requireRgba(const Image& image, const std::string& what);

}  // namespace btf
