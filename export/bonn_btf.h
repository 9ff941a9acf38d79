// Bonn's factorized BTF file (the DFMF layout of the UBO2014 files, signature "!DFMF08FCR"),
// as the public readers read it: zeroeffects/btf's LoadBTF (btf.hh, used by BTF_extractor
// and its renderer plugins) and cgbonn/btflib's read_ubo_dfmf.m. All values little-endian.
//
//   "!DFMF08FC" then "R" (rotations follow the texture size; both readers accept it, btflib
//   only reads DFMF files with it, zeroeffects also without)
//   meta data, its byte count first (Size counts itself and everything through the names):
//     uint32 Size, uint32 Version (4), char[80] measurement setup, char[80] image sensor,
//     char[80] light source, float ppmm, float[3] RGB scale,
//     uint32 cosine flag (Version > 1), uint32 n + n bytes of XML (Version > 2),
//     uint32 channels C + per channel uint32 n + n bytes of its name (Version > 3; else RGB)
//   direction sampling: uint32 V, then per view float theta, float phi (radians), uint32 L
//     and L x (float theta, float phi): the lights, the same list after every view
//   uint32 width W, uint32 height H; uint32 rotations N + N x 9 floats (with "R")
//   uint32 components (the most of any channel), int32 colour model (0: the channels are
//   the values; other models decorrelate, see btflib's undecorrelate.m), float[3] colour
//   mean, float[9] colour transform (row-major)
//   per channel c: uint8 scalar size s (2 half, 4 float, 8 double), uint32 K_c,
//     uint32 rows (V L), uint32 columns (W H), K_c singular values, U (rows x K_c, row-major:
//     row = view L + light), S x V (columns x K_c, row-major: column = y W + x, row y = 0
//     the image's top), each s bytes a value
//   and nothing after.
// value_c(view, light, x, y) = sum_k U[view L + light][k] SxV[y W + x][k].
//
// The two readers agree on this pixel order: btflib's decode_dfmf_texture reshapes a
// column to [w, h] (x fastest) with MATLAB's row 1 on top; LoadBTF flips the rows into its
// bottom-up memory and writes TGAs with a bottom-left origin. A reader taking the first
// column as 0 must make K_c at least 1 (both read max(1, K_c) components).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace btf {

inline constexpr const char* kBonnSignature = "!DFMF08FC";
inline constexpr int kBonnHeaderVersion = 4;
inline constexpr int kBonnTextLength = 80;  // measurement setup, image sensor, light source

struct BonnChannel {
    std::string name;             // "R", "G", "B"
    int scalar_size = 4;          // bytes per value in the file: 2 (half), 4 (float), 8 (double)
    int components = 0;           // K_c
    std::vector<float> singular;  // K_c singular values (not needed to reconstruct)
    std::vector<float> u;         // rows x K_c, row-major
    std::vector<float> sxv;       // columns x K_c, row-major
};

struct BonnBtf {
    int header_version = kBonnHeaderVersion;
    bool rotations_flag = true;  // the "R" after the signature
    std::string measurement_setup;
    std::string image_sensor;
    std::string light_source;
    float ppmm = 0.0f;  // pixels per millimetre; 0 = not known
    std::array<float, 3> rgb_scale{1.0f, 1.0f, 1.0f};
    bool cosine_flag = false;
    std::string xml;
    std::vector<std::array<float, 2>> views;   // (theta, phi), radians
    std::vector<std::array<float, 2>> lights;  // the same for every view
    int width = 0;
    int height = 0;
    std::vector<std::array<float, 9>> rotations;
    int color_model = 0;
    std::array<float, 3> color_mean{0.0f, 0.0f, 0.0f};
    std::array<float, 9> color_transform{1, 0, 0, 0, 1, 0, 0, 0, 1};
    std::vector<BonnChannel> channels;

    size_t rows() const { return views.size() * lights.size(); }
    size_t columns() const { return size_t(width) * size_t(height); }
};

// Channel c of (view, light) at pixel (x, y), row y = 0 the top; indices unchecked.
float bonnValue(const BonnBtf& btf, int channel, int view, int light, int x, int y);

// The file's bytes. Throws Error when a size disagrees with the header (U or S x V of the
// wrong length, a scalar size other than 2, 4 or 8, a text longer than 80 bytes).
std::string serializeBonnBtf(const BonnBtf& btf);
// Writes atomically (core/atomic_file.h). Throws Error naming the file.
void writeBonnBtf(const std::filesystem::path& path, const BonnBtf& btf);

}  // namespace btf
