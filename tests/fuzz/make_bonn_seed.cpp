// Writes the Bonn target's seeds (tests/fuzz/corpus/bonn/) with the project's own writer:
// a version 4 file with the "R" signature, one channel per scalar size (half, float, double)
// and a rotation, a version 1 file without "R", and truncations of the first.
#include "export/bonn_btf.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

namespace {

using namespace btf;

// 2 views x 3 lights of a 4 x 4 texture, K = 2: a few hundred bytes per channel.
BonnBtf small(int header_version, bool rotations) {
    BonnBtf b;
    b.header_version = header_version;
    b.rotations_flag = rotations;
    b.measurement_setup = "fuzz seed";
    b.image_sensor = "none";
    b.light_source = "none";
    b.ppmm = 4.0f;
    b.xml = header_version > 2 ? "<btf/>" : "";
    b.views = {{0.0f, 0.0f}, {0.5f, 1.5f}};
    b.lights = {{0.1f, 0.0f}, {0.7f, 2.0f}, {1.2f, 4.0f}};
    b.width = 4;
    b.height = 4;
    if (rotations) b.rotations = {{1, 0, 0, 0, 1, 0, 0, 0, 1}};
    const int scalar_sizes[] = {2, 4, 8};
    const char* names[] = {"R", "G", "B"};
    for (int c = 0; c < 3; ++c) {
        BonnChannel ch;
        ch.name = names[c];
        ch.scalar_size = scalar_sizes[c];
        ch.components = 2;
        ch.singular = {2.0f, 0.5f};
        for (size_t i = 0; i < b.rows() * 2; ++i) ch.u.push_back(0.25f * float(i % 5) - 0.5f);
        for (size_t i = 0; i < b.columns() * 2; ++i) ch.sxv.push_back(std::sin(float(i + c)));
        b.channels.push_back(ch);
    }
    return b;
}

void write(const std::filesystem::path& file, const std::string& bytes) {
    std::ofstream(file, std::ios::binary | std::ios::trunc)
        .write(bytes.data(), std::streamsize(bytes.size()));
}

}  // namespace

int main(int argc, char** argv) {
    if (argc != 2) {
        std::fprintf(stderr, "usage: make_bonn_seed FOLDER\n");
        return 2;
    }
    const std::filesystem::path dir = argv[1];
    std::filesystem::create_directories(dir);
    const std::string v4 = serializeBonnBtf(small(4, true));
    write(dir / "v4_r.btf", v4);
    write(dir / "v1_no_r.btf", serializeBonnBtf(small(1, false)));
    // Cut inside the meta data, the sampling and the last channel.
    for (size_t cut : {size_t(100), size_t(400), v4.size() - 3})
        write(dir / ("v4_r_cut_" + std::to_string(cut) + ".btf"), v4.substr(0, cut));
    return 0;
}
