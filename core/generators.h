// Procedural texture generators: the height fields and maps of the thesis's test surfaces
// (thesis section 5.2: Stones, British Isles, Objects, Text, Anisotropic) and the analytic
// ones (plane, V-grooves), referenced from scene files as {"generator": NAME, ...params}.
//
// Every generator is a pure function of its parameters, the output size and the grid
// (tiled or not): the same inputs give the same texels on every machine and thread count.
// Generators work in texture space, (u, v) in the unit square, sampled on the grid of the
// scene (core/scene.h: texel (i, j) at u = i / (W - 1), v = 1 - j / (H - 1), or i / W and
// 1 - j / H when tiled), so a feature has the same place and shape at any size. With
// `tiled`, patterns repeat with period 1 so the tiles join without seams.
//
// Height generators return 1 channel in [0, 1]. Map generators return RGB or RGBA (A as in
// the scene's texture meaning: Oren-Nayar sigma in radians for diffuse maps, Beckmann m or
// shininess s for specular maps). Some map generators read the scene's height map (the
// land mask of the islands, the gaps between stones) so they agree with any height map,
// generated or loaded from a file.
#pragma once

#include "core/image.h"

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace btf {

enum class GeneratorParamType { Number, Integer, String };

struct GeneratorParam {
    std::string name;
    GeneratorParamType type;
    nlohmann::json default_value;  // a number, an integer or a string (by type)
    double min = 0.0;              // inclusive range of numbers and integers
    double max = 0.0;
    std::string doc;
    // For strings: returns "" when the value is acceptable, else the problem (one line).
    std::string (*check)(const std::string& value) = nullptr;
};

// What a generator gets: the output size, the grid, its parameters (complete: every
// declared parameter present and valid, see completeGeneratorParams) and, for generators
// with needs_height, the scene's height map (1 channel, width x height).
struct GeneratorInput {
    int width = 0;
    int height = 0;
    bool tiled = false;
    const Image* height_map = nullptr;
    nlohmann::json params;
};

struct GeneratorInfo {
    std::string name;
    std::string doc;
    int channels = 1;           // 1 = height field, 3 = RGB, 4 = RGBA
    bool needs_height = false;  // reads GeneratorInput::height_map (so it cannot make one)
    std::vector<GeneratorParam> params;
    Image (*run)(const GeneratorInput& input) = nullptr;
};

// All generators, in documentation order.
const std::vector<GeneratorInfo>& generatorList();

// The generator called `name`, or nullptr.
const GeneratorInfo* findGenerator(const std::string& name);

// Checks `given` (an object of parameter values, without "generator" and "size") against
// the generator's declaration and returns it with every default filled in. Throws Error
// naming `key` + "." + the parameter on an unknown parameter, a wrong type or a value out
// of range, e.g. "height.stones: expected an integer in [1, 256], got 0.5".
nlohmann::json completeGeneratorParams(const GeneratorInfo& info, const nlohmann::json& given,
                                       const std::string& key);

// Runs generator `name` with `params` (completed as above, so defaults may be left out).
// Preconditions: width, height >= 1; height_map is a 1-channel width x height image when the
// generator needs_height. Throws Error on an unknown generator or bad parameters.
Image generateTexture(const std::string& name, const nlohmann::json& params, int width, int height,
                      bool tiled = false, const Image* height_map = nullptr);

}  // namespace btf
