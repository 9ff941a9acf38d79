// Writes the environment target's seeds (tests/fuzz/corpus/environment/) with the project's
// own image writer and OpenImageIO: small latitude-longitude maps (width = 2 x height) as
// float, half, grey and PNG files, one with a sun of 10^6 beside a dim sky, one Radiance HDR,
// and one with a NaN texel, which the reader refuses.
#include "core/image.h"

#include <OpenImageIO/imageio.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <vector>

namespace {

using namespace btf;

Image sky(int height, int channels, float value) {
    return Image(2 * height, height, channels, value);
}

// An RGBA half-float EXR (the alpha dropped by the reader).
bool writeHalf(const std::filesystem::path& path) {
    auto out = OIIO::ImageOutput::create(path.string());
    const OIIO::ImageSpec spec(8, 4, 4, OIIO::TypeDesc::HALF);
    std::vector<float> texels(8 * 4 * 4, 0.75f);
    return out && out->open(path.string(), spec) &&
           out->write_image(OIIO::TypeDesc::FLOAT, texels.data()) && out->close();
}

}  // namespace

int main(int argc, char** argv) {
    if (argc != 2) {
        std::fprintf(stderr, "usage: make_environment_seed FOLDER\n");
        return 2;
    }
    const std::filesystem::path dir = argv[1];
    std::filesystem::create_directories(dir);
    writeImage(dir / "uniform.exr", sky(4, 3, 1.0f));
    Image sun = sky(8, 3, 0.1f);
    for (int c = 0; c < 3; ++c) sun.texel(5, 1)[c] = 1e6f;
    writeImage(dir / "sun_1e6.exr", sun);
    writeImage(dir / "sun_1e6.hdr", sun);
    writeImage(dir / "grey.exr", sky(4, 1, 0.5f));
    writeImage(dir / "ldr.png", sky(4, 3, 0.5f));
    Image nan = sky(4, 3, 1.0f);
    nan.texel(2, 1)[1] = std::numeric_limits<float>::quiet_NaN();
    writeImage(dir / "nan.exr", nan);
    if (!writeHalf(dir / "half_rgba.exr")) {
        std::fprintf(stderr, "make_environment_seed: cannot write half_rgba.exr\n");
        return 1;
    }
    return 0;
}
