#include "synth/content_hash.h"

#include "core/package.h"
#include "synth/raw_io.h"

#include <cstdint>
#include <cstdio>

namespace btf {
namespace {

// FNV-1a, 64 bits (Fowler, Noll, Vo): one multiply per byte, ample to tell runs apart.
struct Fnv1a {
    uint64_t state = 14695981039346656037ull;
    void add(const void* data, size_t bytes) {
        const auto* p = static_cast<const unsigned char*>(data);
        for (size_t i = 0; i < bytes; ++i) state = (state ^ p[i]) * 1099511628211ull;
    }
    void add(const std::string& text) {
        const uint64_t size = text.size();  // the length keeps "ab"+"c" apart from "a"+"bc"
        add(&size, sizeof(size));
        add(text.data(), text.size());
    }
    void add(const Image& image) {
        const int32_t shape[3] = {image.width, image.height, image.channels};
        add(shape, sizeof(shape));
        add(image.data.data(), image.data.size() * sizeof(float));
    }
};

}  // namespace

std::string programVersion() {
    return "btf-synth synthesis " + std::to_string(kSynthesisVersion) + ", package " +
           std::to_string(kPackageFormatVersion) + ", raw " + std::to_string(kRawBtfVersion);
}

std::string contentHash(const Scene& scene) {
    Fnv1a hash;
    hash.add(programVersion());
    hash.add(scene.json.dump());
    hash.add(scene.height);
    hash.add(scene.ambient.image);
    hash.add(scene.diffuse.image);
    hash.add(scene.specular.image);
    char text[17];
    std::snprintf(text, sizeof(text), "%016llx", static_cast<unsigned long long>(hash.state));
    return text;
}

}  // namespace btf
