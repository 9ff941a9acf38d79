// Scene file loading and validation (README, "Scenes"; version 1). Texture slots live
// in core/scene_slots.cpp, --set overrides in core/scene_override.cpp, sampling in texture.cpp.
//
// Keys and defaults (a key not given takes its default; Scene::json holds the result):
//   version                  required, must be 1
//   name                     the scene file's stem ("scene" for JSON built in code)
//   height                   {"generator": "plane", "size": 64, "level": 0}  (1 channel)
//   depth                    0.1          (>= 0; volume thickness relative to its side)
//   ambient                  {"value": [0, 0, 0]}                     (RGB, >= 0)
//   diffuse.model            "lambert"    (lambert | oren-nayar | none)
//   diffuse.map              {"value": [0.5, 0.5, 0.5, 0]}            (RGB >= 0, A = sigma)
//   specular.model           "none"       (blinn-phong | cook-torrance | none)
//   specular.map             {"value": [0.04, 0.04, 0.04, A]}, A = 32 for blinn-phong, else 0.3
//   light.intensity          1.0          (>= 0; E0)
//   light.environment        none         (core/environment.h makeEnvironment: file, value
//                                         or generator "sky"); with it light.rotation 0
//                                         (degrees about +z) and light.samples 64
//   shadows                  true
//   interreflection.bounces  0
//   interreflection.samples  16
//   tiled                    false
//   base.shape               "plane"      (plane | torus | sphere)
//   base.params              torus: {"major_radius": 1.0, "minor_radius": 0.4 (< major),
//                                    "repeat": [8, 3]}; sphere: {"radius": 1.0,
//                                    "repeat": [8, 4]}; plane: {} (core/base_surface.h;
//                                    torus and sphere need "tiled": true)
//   btf.resolution           64           (power of two)
//   btf.spp                  4
//   btf.components           [16, 4, 4]   ([Y, Cb, Cr] integers >= 0, or "Y/Cb/Cr")
//   btf.border               "average"    (none | black | average | impute-N)
//   btf.mean                 "direct"     (direct | fit)
//   btf.seed                 0            (integer >= 0)
//   btf.storage              "compact"    (compact | float; compact quantizes the height and
//                                         colour maps here, core/package_storage.h)
//   btf.directions           "ecke2012-81" (ecke2012-81 | ubo2003-81 | ubo2014-151:
//                                         core/directions.h; recorded only when given)
// Integer ranges (resolution, spp, components, impute-N, bounces, samples, sizes): core/limits.h.
// Texture slots: {"file": PATH} (relative to the scene file; stored absolute in Scene::json),
// {"value": [...]} (1 x 1: height 1 number is refused, ambient 1 or 3, maps 1, 3 or 4), or
// {"generator": NAME, "size": N or [W, H], ...} (core/generators.h; size defaults to 512 for
// the height map and to the height map's size for the other slots).
// Channels: the height map takes channel 0 of 1- and 2-channel files and the Rec. 709
// luminance of RGB(A) files; RGB slots replicate grey and drop alpha; RGBA slots take grey
// for 1 channel, grey + alpha for 2, and A = 0 for 3 channels.
// Texel checks: finite everywhere; heights in [0, 1]; RGB >= 0; diffuse A (sigma) in
// [0, pi/2] with oren-nayar; specular A: m > 0 with cook-torrance, s >= 0 with blinn-phong.
#include "core/scene.h"

#include "core/base_surface.h"
#include "core/error.h"
#include "core/json_reader.h"
#include "core/limits.h"
#include "core/math.h"
#include "core/names.h"
#include "core/package_storage.h"
#include "core/scene_slots.h"
#include "core/ycbcr.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <tuple>

namespace btf {

using nlohmann::json;
namespace fs = std::filesystem;

namespace {

// components: [Y, Cb, Cr] or the thesis's preset notation "Y/Cb/Cr".
void readComponents(Reader& r, BtfSettings& btf) {
    const json* c = r.find("components");
    json components = json::array({16, 4, 4});
    if (c && c->is_string()) {
        const std::string s = c->get<std::string>();
        components = json::array();
        size_t start = 0;
        while (start <= s.size()) {
            const size_t slash = std::min(s.find('/', start), s.size());
            const std::string part = s.substr(start, slash - start);
            const bool digits = allDigits(part) && part.size() <= 6;
            components.push_back(digits ? json(std::stoi(part)) : json(part));
            start = slash + 1;
        }
    } else if (c) {
        components = *c;
    }
    bool ok = components.is_array() && components.size() == 3;
    for (const auto& x : components) ok = ok && isIntegral(x) && x.get<double>() >= 0;
    if (!ok) {
        throw Error(
            "btf.components: expected [Y, Cb, Cr] (integers >= 0) or a string like "
            "\"16/4/4\", got " +
            (c ? c->dump() : components.dump()));
    }
    for (size_t k = 0; k < 3; ++k) {
        const double n = components[k].get<double>();
        if (!kComponents.admits(int64_t(std::min(n, 1e18))))
            throw Error("btf.components: " + components[k].dump() + " for " +
                        std::string(kChannelNames[k]) + " is outside " + rangeText(kComponents));
        btf.components[k] = int(n);
    }
    r.out("components") = json::array({btf.components[0], btf.components[1], btf.components[2]});
}

void readBorder(Reader& r, BtfSettings& btf) {
    const std::string border = r.text("border", toString(BorderMode::Average));
    const auto parsed = parseBorder(border);
    if (!parsed || (parsed->first == BorderMode::Impute && !kImputePasses.admits(parsed->second)))
        throw Error("btf.border: '" + border + "' is not one of " + borderNameList() + " (N in " +
                    std::to_string(kImputePasses.min) + ".." + std::to_string(kImputePasses.max) +
                    ")");
    std::tie(btf.border, btf.impute_passes) = *parsed;
    r.out("border") = borderName(btf.border, btf.impute_passes);
}

uint64_t readSeed(Reader& r) {
    const json* seed = r.find("seed");
    if (seed && !(seed->is_number_unsigned() || (isIntegral(*seed) && seed->get<double>() >= 0)))
        throw Error("btf.seed: expected an integer >= 0, got " + seed->dump());
    const uint64_t value = !seed                        ? 0
                           : seed->is_number_unsigned() ? seed->get<uint64_t>()
                                                        : uint64_t(seed->get<double>());
    r.out("seed") = value;
    return value;
}

// The default set is recorded only when named, so a scene without the key keeps its
// effective JSON (and its packages' content hash) as it was.
void readDirections(Reader& r, BtfSettings& btf) {
    const json* v = r.find("directions");
    if (!v) return;
    std::string known;
    for (const std::string& n : DirectionSet::knownNames())
        known += (known.empty() ? "" : ", ") + n;
    if (!v->is_string())
        throw Error("btf.directions: " + v->dump() + " is not a direction set's name (" + known +
                    ")");
    try {
        btf.directions = DirectionSet::named(v->get<std::string>());
    } catch (const Error& e) {
        throw Error(std::string("btf.directions: ") + e.what());
    }
    r.out("directions") = btf.directions.name();
}

void readBtf(Reader& top, BtfSettings& btf) {
    Reader r(
        top.find("btf"), "btf", top.out("btf"),
        {"resolution", "spp", "components", "border", "mean", "seed", "storage", "directions"});
    btf.resolution = int(r.integer("resolution", 64, kResolution));
    if (!isPowerOfTwo(btf.resolution))
        throw Error("btf.resolution: " + std::to_string(btf.resolution) + " is not a power of two");
    btf.spp = int(r.integer("spp", 4, kSpp));
    readComponents(r, btf);
    readBorder(r, btf);
    btf.mean = r.choice("mean", MeanMode::Direct);
    btf.seed = readSeed(r);
    btf.storage = r.choice("storage", PackageStorage::Compact);
    readDirections(r, btf);
}

void readVersion(const Reader& top, json& eff) {
    const json* version = top.find("version");
    if (!version) throw Error("version: missing (this reader knows version 1)");
    if (!isIntegral(*version) || version->get<double>() != 1)
        throw Error("version: " + version->dump() + " is not supported (only version 1)");
    eff["version"] = 1;
}

// The environment and its rotation and samples are recorded only when given, so a scene
// without one keeps its effective JSON (and its packages) as they were.
void readEnvironment(Reader& light, Scene& scene, const fs::path& base_dir) {
    const json* slot = light.find("environment");
    if (!slot) {
        for (const char* key : {"rotation", "samples"})
            if (light.find(key)) throw Error(light.name(key) + ": needs light.environment");
        return;
    }
    const float rotation = radians(float(light.number("rotation", 0.0, -1e6, 1e6)));
    scene.environment_samples = int(light.integer("samples", 64, kEnvironmentSamples));
    scene.environment = std::make_shared<const Environment>(
        makeEnvironment(*slot, base_dir, rotation, &light.out("environment")));
}

void readLight(Reader& top, Scene& scene, const fs::path& base_dir) {
    {
        Reader light(top.find("light"), "light", top.out("light"),
                     {"intensity", "environment", "rotation", "samples"});
        scene.light_intensity = float(light.number("intensity", 1.0, 0.0, 1e300));
        readEnvironment(light, scene, base_dir);
    }
    Reader ir(top.find("interreflection"), "interreflection", top.out("interreflection"),
              {"bounces", "samples"});
    scene.bounces = int(ir.integer("bounces", 0, kBounces));
    scene.bounce_samples = int(ir.integer("samples", 16, kBounceSamples));
}

void readBase(Reader& top, Scene& scene) {
    Reader base(top.find("base"), "base", top.out("base"), {"shape", "params"});
    scene.base = base.choice("shape", BaseShape::Plane);
    const json* params = base.find("params");
    if (params && !params->is_object())
        throw Error("base.params: expected an object, got " + params->dump());
    // Validated here (core/base_surface.h: names the bad key; curved bases need a tiled
    // scene) and stored with the shape's defaults filled in.
    scene.base_params =
        BaseSurface::make(scene.base, params ? *params : json::object(), scene.tiled).params();
    base.out("params") = scene.base_params;
}

// The lighting models, then the height map and the textures on its grid.
void readSurface(Reader& top, Scene& scene, const fs::path& base_dir) {
    Reader diffuse(top.find("diffuse"), "diffuse", top.out("diffuse"), {"model", "map"});
    Reader specular(top.find("specular"), "specular", top.out("specular"), {"model", "map"});
    scene.diffuse_model = diffuse.choice("model", DiffuseModel::Lambert);
    scene.specular_model = specular.choice("model", SpecularModel::None);

    SlotContext ctx;
    ctx.base_dir = base_dir;
    ctx.tiled = scene.tiled;
    ctx.diffuse_model = scene.diffuse_model;
    ctx.specular_model = scene.specular_model;
    scene.height =
        readSlot(top, "height", json{{"generator", "plane"}, {"size", 64}}, Slot::Height, ctx);
    ctx.height = &scene.height;
    scene.ambient.image = readSlot(top, "ambient", json{{"value", {0, 0, 0}}}, Slot::Ambient, ctx);
    scene.diffuse.image =
        readSlot(diffuse, "map", json{{"value", {0.5, 0.5, 0.5, 0}}}, Slot::Diffuse, ctx);
    const double default_a = scene.specular_model == SpecularModel::BlinnPhong ? 32.0 : 0.3;
    scene.specular.image = readSlot(specular, "map", json{{"value", {0.04, 0.04, 0.04, default_a}}},
                                    Slot::Specular, ctx);
}

Scene buildScene(json doc, const fs::path& base_dir, const std::vector<std::string>& overrides,
                 const std::string& default_name) {
    for (const auto& o : overrides) applyOverride(doc, o);
    if (!doc.is_object()) throw Error("the scene must be a JSON object, got " + doc.dump());
    Scene scene;
    Reader top(&doc, "", scene.json,
               {"version", "name", "height", "depth", "ambient", "diffuse", "specular", "light",
                "shadows", "interreflection", "tiled", "base", "btf"});
    readVersion(top, scene.json);
    scene.name = top.text("name", default_name);
    scene.depth = float(top.number("depth", 0.1, 0.0, 1e300));
    scene.shadows = top.boolean("shadows", true);
    scene.tiled = top.boolean("tiled", false);
    readLight(top, scene, base_dir);
    readBase(top, scene);
    readBtf(top, scene.btf);
    readSurface(top, scene, base_dir);
    // The synthesizer traces what the package will store (core/package_storage.h).
    if (scene.btf.storage == PackageStorage::Compact) quantizeForStorage(scene);
    return scene;
}

Scene buildLabelled(json doc, const fs::path& base_dir, const std::vector<std::string>& overrides,
                    const std::string& default_name, const std::string& label) {
    try {
        return buildScene(std::move(doc), base_dir, overrides, default_name);
    } catch (const Error& e) {
        throw Error(label + ": " + e.what());
    } catch (const json::exception& e) {
        throw Error(label + ": " + e.what());  // a JSON access the checks above missed
    }
}

}  // namespace

Scene sceneFromJson(json json_doc, const fs::path& base_dir,
                    const std::vector<std::string>& overrides) {
    return buildLabelled(std::move(json_doc), base_dir, overrides, "scene", "scene");
}

Scene loadScene(const fs::path& file, const std::vector<std::string>& overrides) {
    const std::string label = "scene " + file.string();
    std::error_code ec;
    if (!fs::is_regular_file(file, ec)) throw Error(label + ": file not found");
    if (fs::file_size(file, ec) > uintmax_t(kMaxSceneFileBytes))
        throw Error(label + ": " + std::to_string(fs::file_size(file, ec)) +
                    " bytes; a scene file holds at most " +
                    std::to_string(kMaxSceneFileBytes >> 20) + " MiB (textures are files)");
    std::ifstream stream(file);
    if (!stream) throw Error(label + ": cannot open the file");
    json doc = parseJson(stream, label);
    if (doc.is_discarded()) {
        // Parse again with exceptions for the position of the error.
        std::ifstream again(file);
        try {
            doc = json::parse(again);
        } catch (const json::exception& e) {  // a syntax error or a number out of range
            throw Error(label + ": invalid JSON: " + e.what());
        }
    }
    Scene scene =
        buildLabelled(std::move(doc), file.parent_path(), overrides, file.stem().string(), label);
    scene.file = file;
    return scene;
}

}  // namespace btf
