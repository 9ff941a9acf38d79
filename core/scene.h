// Scene: the height field, the Ta/Td/Ts textures, the lighting models and the effects to
// simulate, loaded from a version-1 scene file (README, "Scenes").
#pragma once

#include "core/directions.h"
#include "core/environment.h"
#include "core/image.h"
#include "core/modes.h"

#include <glm/glm.hpp>
#include <nlohmann/json.hpp>

#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace btf {

// A texture on the height field's grid. Texel (i, j) of a W x H texture sits at
// u = i / (W - 1), v = 1 - j / (H - 1) (the same grid as the height samples; a tiled scene
// repeats with period 1, texel i at u = i / W). A 1 x 1 texture is a constant.
struct Texture {
    Image image;
    // Bilinear sample at (u, v), clamped to the border (or wrapped when `tiled`).
    // Writes image.channels floats to out.
    void sample(float u, float v, bool tiled, float* out) const;
    // sample() as RGBA, the slots' convention (Ta RGB, Td / Ts RGBA): grey for 1 or 2
    // channels (the second is alpha), alpha 0 when absent. At most 16 channels.
    glm::vec4 rgbaAt(float u, float v, bool tiled) const;
    static glm::vec4 rgba(const float* texel, int channels);
    bool isConstant() const { return image.width == 1 && image.height == 1; }
};

struct BtfSettings {
    int resolution = 64;                      // rectified image side R (pixels)
    int spp = 4;                              // stratified samples per pixel
    std::array<int, 3> components{16, 4, 4};  // PCA components for Y, Cb, Cr
    BorderMode border = BorderMode::Average;  // empty-pixel handling (thesis 3.4)
    int impute_passes = 0;                    // N of "impute-N"
    MeanMode mean = MeanMode::Direct;         // mean ABRDF encoding (thesis 3.3.2)
    // Package storage. Scene files default to compact, and the reader then quantizes the
    // height and colour maps as the package will store them (core/package_storage.h), so the
    // synthesizer traces the stored surface; a Scene built in code stores float unless set.
    PackageStorage storage = PackageStorage::Float;
    uint64_t seed = 0;        // Monte Carlo seed
    DirectionSet directions;  // btf.directions: the views' and lights' set (thesis by default)
};

struct Scene {
    std::string name;
    std::filesystem::path file;  // the scene file it was loaded from (empty if built in code)

    Image height;        // 1 channel, W x H samples in [0, 1]; see the grid above
    float depth = 0.1f;  // thickness of the volume relative to its side

    Texture ambient;   // Ta: RGB, added unlit
    Texture diffuse;   // Td: RGB albedo + A = Oren-Nayar sigma (radians)
    Texture specular;  // Ts: RGB (ks or F0) + A = shininess s or Beckmann m
    DiffuseModel diffuse_model = DiffuseModel::Lambert;
    SpecularModel specular_model = SpecularModel::None;

    float light_intensity = 1.0f;  // E0
    // light.environment (core/environment.h), with light.rotation applied; null without one.
    // light.samples: environment samples per primary hit in the Embree ground truth.
    std::shared_ptr<const Environment> environment;
    int environment_samples = 64;
    bool shadows = true;
    int bounces = 0;          // interreflection bounces (0 = direct light only)
    int bounce_samples = 16;  // interreflection samples per hit
    bool tiled = false;       // the surface repeats with period 1 (no side walls)
    // Whether the height field is the material's surface: false for an image set imported
    // without --height (its plane is a stand-in), written as btf:surface = "none". Not a
    // scene file key.
    bool surface = true;
    BaseShape base = BaseShape::Plane;
    nlohmann::json base_params = nlohmann::json::object();

    BtfSettings btf;

    // The effective scene as JSON: the file with --set overrides applied and every default
    // filled in. Stored in the package header; loading it again gives the same scene.
    nlohmann::json json;
};

// Loads and validates a scene file, applying `overrides` ("KEY=VALUE", dotted keys, VALUE
// parsed as JSON or else taken as a string) before validation. Throws Error with one line
// naming the key or file on: an unknown key, a wrong type or value, a missing or unreadable
// file, texture sizes that differ from the height map (1 x 1 constants excepted), or a
// non-finite texel.
Scene loadScene(const std::filesystem::path& file, const std::vector<std::string>& overrides = {});

// The same from an already parsed JSON document; relative texture paths resolve against
// `base_dir`.
Scene sceneFromJson(nlohmann::json json, const std::filesystem::path& base_dir,
                    const std::vector<std::string>& overrides = {});

// Applies one "KEY=VALUE" override to a JSON document (creating objects along the path).
void applyOverride(nlohmann::json& json, const std::string& assignment);

}  // namespace btf
