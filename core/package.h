// The package file NAME.btf.exr (README, "Package file"): one multi-part OpenEXR file
// holding every texture the runtime uploads, exactly as it uploads them, and the header
// attributes that say how to read them. writePackage / readPackage are the only way in and
// out; readPackage validates every size against the attributes and refuses anything else
// with one line naming the file and what is wrong.
//
// Notation: R = btf.resolution, L = number of pyramid levels with sizes s_0 = R > s_1 > ...
// > s_{L-1} <= 4 (pyramidLevelSizes), level 0 the finest Laplacian level, level L-1 the
// Gaussian level (thesis 3.3.1: L64, L32, L16, L8, G4 for R = 64). Channels c = 0, 1, 2 are
// Y, Cb, Cr (core/ycbcr.h). n_c = component slots of channel c (attribute btf:components),
// G_c = ceil(n_c / 4) texel groups of channel c, G = G_Y + G_Cb + G_Cr; group g belongs to
// channel c when first_group[c] <= g < first_group[c] + G_c, with first_group = (0, G_Y,
// G_Y + G_Cb), and holds that channel's components 4 (g - first_group[c]) + 0..3 in its
// R, G, B, A. Directions: view and light indices 0..n-1 of the package's direction set
// (btf:directions, core/directions.h; the thesis's 81 by default); n below is its count.
//
// Storage: in memory every part is float, as below; the file keeps them 32-bit float
// (btf:storage = float) or, for btf:storage = compact, each part in the encoding of
// core/package_storage.h (attribute btf:encoding per part): half eigen and weight maps, a
// 2-channel unorm16 relief map (height, cone ratio; slopes derived on reading), colour maps by
// value, no index maps (computed on reading). Decoding is exact: the values read back are the
// values written.
//
// Parts (channels named R, G, B[, A]; row 0 of a part is its first row in
// memory, so an upload "as is" puts file row y at GL texel row y: use texelFetch(ivec2(x, y))
// with the coordinates below). Every part's data window starts at (0, 0); all parts share one
// display window, the union of their data windows (OpenEXR wants one display window).
//
//  part           channels  size (w x h)          texel (x, y) holds
//  eigen          RGBA      n L x n G             x = n k + light, y = n g + view: eigen-ABRDF
//                                                 values e_kj(view, light) (thesis eq. 3.11) of
//                                                 level k, group g's 4 components
//  weight         RGBA      see weightMapSize     tile (k, g) at weightTileOrigin(k, g), s_k x
//                                                 s_k texels: (origin.x + px, origin.y + py) =
//                                                 weights d_kj of pixel (px, py) of level k
//                                                 (thesis eq. 3.10); py = 0 is the image's top
//                                                 (v = 1) row, as in the raw BTF
//  mean           RGB       n x n                 x = light, y = view: mean ABRDF mu (Y, Cb,
//                                                 Cr) of the Gaussian level (thesis 3.3.2)
//  mean_fit       RGB       4 x 1                 only with btf:mean = fit: x = 0 ka, 1 kd,
//                                                 2 ks (each Y, Cb, Cr), 3 (s, 0, 0); see
//                                                 evalMeanFit
//  index          RGB       512 x 256             x: phi in [0, 2 pi), y: theta in [0, pi/2]
//                                                 (row 0 = theta 0), at texel centres: the
//                                                 three nearest direction indices (exact
//                                                 integers as floats) (buildIndexMap)
//  index_weight   RGB       512 x 256             their barycentric weights (sum 1)
//  projection     RGB       2 x n                 y = view: (0, y) = (sx, sy, tx),
//                                                 (1, y) = (ty, ox, oy) of
//                                                 core/projection.h's RectifyingProjection
//  relief         RGBA      height-map size       the relief map (core/relief_map.h)
//  ambient        RGB       1 x 1 or relief size  Ta
//  diffuse        RGBA      1 x 1 or relief size  Td (RGB albedo, A = Oren-Nayar sigma)
//  specular       RGBA      1 x 1 or relief size  Ts (RGB ks or F0, A = s or Beckmann m)
//
// Slots at or above a level's kept count (btf:level_components) hold 0 in both maps, so a
// shader may loop over all n_c slots of every level. With G = 0 (no components at all) the
// eigen and weight parts are 1 x 1 zero texels, as EXR has no empty images.
//
// Weight-map tiles: level 0's G tiles lie side by side in the top strip (height s_0); the
// other levels' tiles lie side by side, level by level, in a second strip of height s_1 below
// it. A renderer that filters the weight map linearly must clamp its coordinates to half a
// texel inside a tile, or it blends a neighbouring tile in.
//
// Reconstruction of channel c at image pixel (x, y) of the R x R image of (view, light),
// levels k = f .. L-1 (f = finest level used; thesis algorithm 3):
//     value_c = mu_c(view, light)                                   (or the fitted mean)
//             + sum_k sum_j weight(k, c, j, x >> k, y >> k) * eigen(k, c, j, view, light)
// then RGB = ycbcrToRgb(Y, Cb, Cr). reconstructImage does exactly this on the CPU.
//
// Header attributes (on the first part, "eigen"; `oiiotool --info -v` lists them):
//   btf:format_version  int     kPackageFormatVersion (1 is read too: float storage)
//   btf:storage         string  float | compact (version 2)
//   btf:directions      string  the direction set, DirectionSet::attribute(): name and rings
//                               (kPackageDirectionSet, the thesis's, by default)
//   btf:resolution      int     R
//   btf:levels          int     L
//   btf:level_sizes     string  "64,32,16,8,4"
//   btf:components      string  "n_Y,n_Cb,n_Cr": slots per channel in the maps (the most any
//                               level kept; at most what was asked for)
//   btf:requested_components string  btf.components as asked ("16,4,4")
//   btf:level_components string "Y,Cb,Cr;Y,Cb,Cr;..." components kept, level 0 first
//   btf:border          string  none | black | average | impute-N (N in core/limits.h)
//   btf:mean            string  direct | fit
//   btf:color           string  kPackageColorSpace
//   btf:scene           string  the effective scene JSON (Scene::json), for people: no reader
//                               needs it (packages without btf:base_shape excepted, below)
//   btf:seed            string  the scene seed, decimal (EXR has no 64-bit integer)
//   btf:depth float, btf:tiled int (0/1), btf:shadows int (0/1), btf:light_intensity float,
//   btf:diffuse_model string (none | lambert | oren-nayar), btf:specular_model string
//   (none | blinn-phong | cook-torrance): what the relief renderer needs from the scene.
//   btf:base_shape      string  plane | torus | sphere (the scene's base.shape)
//   btf:base_params     string  the scene's effective base.params as a JSON object, every
//                               default filled in (core/base_surface.h), "{}" for the plane
//   btf:content_hash    string  optional: what the package was made from (effective scene,
//                               inputs and program version, synth/content_hash.h), so a
//                               batch can skip a finished package; absent when empty
// Names are those of core/names.h. A package written before btf:base_shape existed reads with
// the base of its btf:scene ("plane" when that has none).
#pragma once

#include "core/directions.h"
#include "core/image.h"
#include "core/modes.h"
#include "core/package_storage.h"

#include <glm/glm.hpp>

#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace btf {

// Version 2 added btf:storage and the compact encodings; version 1 packages (all float) read
// as float storage.
inline constexpr int kPackageFormatVersion = 2;
inline constexpr int kOldestPackageFormatVersion = 1;
inline constexpr const char* kPackageDirectionSet =
    "ecke2012-81: theta 0,17,34,51,68,85 deg with 1,6,12,18,20,24 phi steps, theta-major, phi "
    "ascending from 0";
inline constexpr const char* kPackageColorSpace =
    "YCbCr BT.601 full range, no offsets, linear (shaders/ycbcr.glsl)";
inline constexpr int kIndexMapWidth = 512;   // phi texels
inline constexpr int kIndexMapHeight = 256;  // theta texels
inline constexpr int kComponentsPerTexel = 4;

// Pyramid level sizes for image side R >= 1: s_0 = R, s_{k+1} = ceil(s_k / 2), down to the
// first size <= 4 (thesis 3.3.1: the Gaussian level is 4 x 4 for R = 64). A pixel (x, y) of
// level k has its parent at (x / 2, y / 2) in level k + 1, so level-0 pixel (x, y) lies in
// (x >> k, y >> k) of level k.
std::vector<int> pyramidLevelSizes(int resolution);

// The 10-parameter Blinn-Phong fit of the mean ABRDF (thesis eq. 3.12 after Ma et al. 2005,
// fitted to all of Y, Cb, Cr as thesis 3.3.2 does). Vectors hold (Y, Cb, Cr).
struct MeanFit {
    glm::vec3 ka{0.0f};
    glm::vec3 kd{0.0f};
    glm::vec3 ks{0.0f};
    float shininess = 1.0f;  // s in [kMinFitShininess, kMaxFitShininess]
};
inline constexpr float kMinFitShininess = 1.0f;
inline constexpr float kMaxFitShininess = 1.0e4f;

// mu(l, v) = ka + kd (n.l) + ks (n.h)^s with n = (0, 0, 1), h = normalize(l + v); unit
// tangent-space vectors. n.l and n.h are clamped to [0, 1] (a light below the horizon adds no
// diffuse term; pow needs a non-negative base), and h falls back to n when l = -v.
glm::vec3 evalMeanFit(const MeanFit& fit, const glm::vec3& light, const glm::vec3& view);

// The 4 x 1 RGB mean_fit part as stored and uploaded: x = 0 ka, 1 kd, 2 ks (each Y, Cb, Cr),
// 3 (s, 0, 0).
Image meanFitImage(const MeanFit& fit);

struct PackageInfo {
    int format_version = kPackageFormatVersion;
    std::string direction_set = kPackageDirectionSet;
    std::string color_space = kPackageColorSpace;
    int resolution = 0;
    std::vector<int> level_sizes;                      // pyramidLevelSizes(resolution)
    std::array<int, 3> components{0, 0, 0};            // slots n_c in the maps
    std::array<int, 3> requested_components{0, 0, 0};  // as asked
    std::vector<std::array<int, 3>> level_components;  // kept, per level
    BorderMode border = BorderMode::Average;
    int impute_passes = 0;  // N of impute-N (0 for the other modes)
    MeanMode mean = MeanMode::Direct;
    std::string scene_json = "{}";
    uint64_t seed = 0;
    float depth = 0.0f;
    bool tiled = false;
    // btf:surface: false ("none") when the relief side is a stand-in plane (an image set
    // imported without --height); relief rendering is then unavailable. Absent: true.
    bool surface = true;
    bool shadows = true;
    float light_intensity = 1.0f;
    DiffuseModel diffuse_model = DiffuseModel::Lambert;
    SpecularModel specular_model = SpecularModel::None;
    BaseShape base_shape = BaseShape::Plane;
    std::string base_params = "{}";                  // JSON object, as btf:base_params
    PackageStorage storage = PackageStorage::Float;  // btf:storage
    // How the ambient, diffuse and specular parts are stored (float unless compact).
    std::array<PartEncoding, 3> colour_encoding{PartEncoding::Float, PartEncoding::Float,
                                                PartEncoding::Float};
    std::string content_hash;  // btf:content_hash, "" = not recorded

    int levels() const { return int(level_sizes.size()); }
    // The set btf:directions names (direction_set holds the attribute's text; a writer sets
    // it to DirectionSet::attribute()). Throws Error for text that is no set.
    DirectionSet directionSet() const { return DirectionSet::fromAttribute(direction_set); }
};

struct Package {
    PackageInfo info;
    Image eigen;  // see the table above
    Image weight;
    Image mean;
    std::optional<MeanFit> mean_fit;  // present exactly when info.mean is Fit
    Image index;
    Image index_weight;
    Image projection;
    Image relief;
    Image ambient;
    Image diffuse;
    Image specular;
    // Read with PackageForm::Stored only: the compact parts in their stored codes, by name;
    // their images above are then left empty.
    StoredParts stored;
};

// Where the texture data of a package lives, from its level sizes and component slots.
struct PackageLayout {
    std::vector<int> level_sizes;
    std::array<int, 3> components{0, 0, 0};
    std::array<int, 3> group_count{0, 0, 0};  // G_c
    std::array<int, 3> first_group{0, 0, 0};
    int groups = 0;                    // G
    int directions = kDirectionCount;  // n, the direction set's count
    glm::ivec2 eigen_size{1, 1};
    glm::ivec2 weight_size{1, 1};

    int levels() const { return int(level_sizes.size()); }
    // Group holding component j (0-based, j < n_c) of channel c, and the texel channel.
    int group(int channel, int component) const {
        return first_group[channel] + component / kComponentsPerTexel;
    }
    // Eigen-map texel of (level, group, view, light).
    glm::ivec2 eigenTexel(int level, int group, int view, int light) const {
        return {directions * level + light, directions * group + view};
    }
    // Top-left texel of weight tile (level, group).
    glm::ivec2 weightTileOrigin(int level, int group) const;
};
PackageLayout packageLayout(const std::vector<int>& level_sizes,
                            const std::array<int, 3>& components,
                            int direction_count = kDirectionCount);
// The layout of a package with this header (its direction set's count).
PackageLayout packageLayout(const PackageInfo& info);

// Values by meaning (bounds unchecked; the package must be valid).
float eigenValue(const Package& package, const PackageLayout& layout, int level, int channel,
                 int component, int view, int light);
float weightValue(const Package& package, const PackageLayout& layout, int level, int channel,
                  int component, int x, int y);
glm::vec3 meanValue(const Package& package, int view, int light);  // (Y, Cb, Cr)

// The package's own reconstruction of BTF image (view, light) in linear RGB, R x R, from
// levels finest_level .. L-1 (coarser levels are nearest-upsampled, as the pyramid does).
// With fitted_mean the mean comes from evalMeanFit at the two directions (requires
// mean_fit). Pixels outside the surface are not known to the package and come out as
// whatever the border filling left there.
Image reconstructImage(const Package& package, int view, int light, int finest_level = 0,
                       bool fitted_mean = false);

// reconstructImage for many images of one package (reconstructImage is this with one image):
// the weights do not depend on the directions, so they are looked up once (weightValue),
// nearest-upsampled to R x R per term; each image then costs one multiply-add per term and
// pixel, summed in reconstructImage's order, so its results are the same bits.
class PackageReconstruction {
public:
    explicit PackageReconstruction(const Package& package, int finest_level = 0);
    Image image(int view, int light, bool fitted_mean = false) const;

private:
    struct Term {
        int level, channel, component;
    };
    const Package& package_;
    PackageLayout layout_;
    DirectionSet set_;
    std::vector<Term> terms_;     // level by level, channel, component: the summation order
    std::vector<float> weights_;  // terms_.size() planes of R x R
};

// Bytes each part's level 0 takes on the GPU as runtime/textures.h uploads it (w x h x
// channels x bytes per channel of its GPU format, which follows the storage), in part order.
std::vector<std::pair<std::string, size_t>> packagePartBytes(const Package& package);

// Throws Error("WHERE: ...") naming the first thing that disagrees with the layout above:
// an attribute out of range, a part of the wrong size or channel count, a non-finite texel,
// an index-map texel that is no direction index.
void validatePackage(const Package& package, const std::string& where);

// Validates, then writes atomically (temporary file beside `path`, renamed at the end; no
// partial file on failure). Throws Error on failure.
void writePackage(const std::filesystem::path& path, const Package& package);

// Which parts readPackage reads: every part, or only the surface (relief map, Ta, Td, Ts and
// the header: what relief rendering needs), leaving the BTF parts empty and unread. The file
// is read part by part, so the BTF parts' data is never decompressed for Surface.
enum class PackageParts { All, Surface };

// In which form readPackage returns the parts: every part as float values (the Package
// above), or, for uploading (what btf-view reads), a compact package's half, unorm16, srgb8 and
// unorm8 parts and its index maps as Package::stored texels, exactly what runtime/textures.h
// uploads, their images left empty (float parts, and every part of a float package, stay
// values). Stored skips decoding to float, and no CPU reconstruction can use such a package.
enum class PackageForm { Values, Stored };

// Reads and validates. Throws Error with one line naming the file and the problem: not an
// EXR / truncated, a missing or unexpected part, a missing attribute or one of the wrong type
// or value, a part whose size or channels disagree with the attributes. Reads format versions
// kOldestPackageFormatVersion..kPackageFormatVersion; a compact package is decoded to the
// exact values it stores (core/package_storage.h), its index maps computed.
Package readPackage(const std::filesystem::path& path, PackageParts parts = PackageParts::All,
                    PackageForm form = PackageForm::Values);

// Validates the header and the surface parts only (a package read with PackageParts::Surface).
void validateSurfacePackage(const Package& package, const std::string& where);

}  // namespace btf
