// Scene files (core/scene.h, README, "Scenes"): every shipped scene loads, defaults,
// --set overrides, strict validation with one-line errors naming the key or file, texture
// files in 8/16-bit PNG and EXR, the effective-JSON round trip and bilinear sampling on
// the height-sample grid.
#include "core/scene.h"

#include "core/error.h"
#include "core/math.h"
#include "test_util.h"

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>

namespace btf {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// Expects `doc` to be refused with one line containing every string in `parts`.
void expectRefused(const json& doc, const std::vector<std::string>& parts,
                   const fs::path& base_dir = {}, const std::vector<std::string>& overrides = {}) {
    const std::string message = test::errorOf([&] { sceneFromJson(doc, base_dir, overrides); });
    ASSERT_FALSE(message.empty()) << "accepted: " << doc.dump();
    EXPECT_EQ(message.find('\n'), std::string::npos) << "not one line: " << message;
    for (const auto& part : parts)
        EXPECT_NE(message.find(part), std::string::npos) << "'" << part << "' not in: " << message;
}

json minimal() {
    return json{{"version", 1}};
}

json with(json doc, const std::string& assignment) {
    applyOverride(doc, assignment);
    return doc;
}

void writeFile(const fs::path& path, const Image& image, OIIO::TypeDesc type) {
    auto out = OIIO::ImageOutput::create(path.string());
    ASSERT_TRUE(out) << path;
    OIIO::ImageSpec spec(image.width, image.height, image.channels, type);
    spec.attribute("oiio:UnassociatedAlpha", 1);
    ASSERT_TRUE(out->open(path.string(), spec));
    ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, image.data.data()));
    ASSERT_TRUE(out->close());
}

// A W x H x C image of distinct values in [0.1, 0.9].
Image pattern(int w, int h, int c) {
    Image image(w, h, c);
    for (size_t i = 0; i < image.data.size(); ++i)
        image.data[i] = 0.1f + 0.8f * float((i * 37) % 101) / 100.0f;
    return image;
}

void expectSameScene(const Scene& a, const Scene& b) {
    EXPECT_EQ(a.name, b.name);
    EXPECT_EQ(a.json, b.json);
    EXPECT_EQ(a.height.data, b.height.data);
    EXPECT_EQ(a.height.width, b.height.width);
    EXPECT_EQ(a.ambient.image.data, b.ambient.image.data);
    EXPECT_EQ(a.diffuse.image.data, b.diffuse.image.data);
    EXPECT_EQ(a.specular.image.data, b.specular.image.data);
    EXPECT_EQ(a.depth, b.depth);
    EXPECT_EQ(a.diffuse_model, b.diffuse_model);
    EXPECT_EQ(a.specular_model, b.specular_model);
    EXPECT_EQ(a.light_intensity, b.light_intensity);
    EXPECT_EQ(a.shadows, b.shadows);
    EXPECT_EQ(a.bounces, b.bounces);
    EXPECT_EQ(a.bounce_samples, b.bounce_samples);
    EXPECT_EQ(a.tiled, b.tiled);
    EXPECT_EQ(a.base, b.base);
    EXPECT_EQ(a.base_params, b.base_params);
    EXPECT_EQ(a.btf.resolution, b.btf.resolution);
    EXPECT_EQ(a.btf.spp, b.btf.spp);
    EXPECT_EQ(a.btf.components, b.btf.components);
    EXPECT_EQ(a.btf.border, b.btf.border);
    EXPECT_EQ(a.btf.impute_passes, b.btf.impute_passes);
    EXPECT_EQ(a.btf.mean, b.btf.mean);
    EXPECT_EQ(a.btf.seed, b.btf.seed);
}

std::vector<fs::path> shippedScenes() {
    std::vector<fs::path> files;
    for (const auto& entry : fs::directory_iterator(test::sourcePath("scenes")))
        if (entry.path().extension() == ".json") files.push_back(entry.path());
    std::sort(files.begin(), files.end());
    return files;
}

TEST(Scene, EveryShippedSceneLoadsWithConsistentTextures) {
    const auto files = shippedScenes();
    for (const char* name :
         {"stones", "islands", "objects", "text", "anisotropic", "plane", "vgroove"}) {
        EXPECT_TRUE(fs::exists(test::sourcePath("scenes") / (std::string(name) + ".json"))) << name;
    }
    for (const auto& file : files) {
        SCOPED_TRACE(file.string());
        const Scene scene = loadScene(file);
        EXPECT_EQ(scene.name, file.stem().string());
        EXPECT_EQ(scene.file, file);
        ASSERT_EQ(scene.height.channels, 1);
        EXPECT_GE(scene.height.width, 2);
        for (float h : scene.height.data) ASSERT_TRUE(h >= 0.0f && h <= 1.0f);
        const std::pair<const Texture*, int> maps[] = {
            {&scene.ambient, 3}, {&scene.diffuse, 4}, {&scene.specular, 4}};
        for (const auto& [texture, channels] : maps) {
            EXPECT_EQ(texture->image.channels, channels);
            EXPECT_TRUE(texture->isConstant() || (texture->image.width == scene.height.width &&
                                                  texture->image.height == scene.height.height));
        }
        EXPECT_EQ(scene.json.at("version"), 1);
        // The effective JSON gives the same scene again, from any folder.
        expectSameScene(scene, sceneFromJson(scene.json, fs::temp_directory_path()));
    }
}

TEST(Scene, StonesIsTheDesignExample) {
    const Scene s = loadScene(test::sourcePath("scenes/stones.json"));
    EXPECT_EQ(s.height.width, 512);
    EXPECT_EQ(s.height.height, 512);
    EXPECT_FLOAT_EQ(s.depth, 0.15f);
    EXPECT_EQ(s.diffuse_model, DiffuseModel::OrenNayar);
    EXPECT_EQ(s.specular_model, SpecularModel::CookTorrance);
    EXPECT_EQ(s.json.at("height").at("seed"), 7);
    EXPECT_EQ(s.json.at("diffuse").at("map").at("generator"), "stones-albedo");
    EXPECT_EQ(s.diffuse.image.width, 512);
    EXPECT_TRUE(s.specular.isConstant());
    EXPECT_FLOAT_EQ(s.specular.image.data[3], 0.3f);
    EXPECT_FLOAT_EQ(s.ambient.image.data[0], 0.02f);
    EXPECT_EQ(s.btf.resolution, 64);
    EXPECT_EQ(s.btf.spp, 4);
    EXPECT_EQ(s.btf.components, (std::array<int, 3>{16, 4, 4}));
    EXPECT_EQ(s.btf.border, BorderMode::Average);
    EXPECT_EQ(s.btf.mean, MeanMode::Direct);
    EXPECT_TRUE(s.shadows);
    EXPECT_FALSE(s.tiled);
}

TEST(Scene, DefaultsFillEveryKey) {
    const Scene s = sceneFromJson(minimal(), {});
    EXPECT_EQ(s.name, "scene");
    EXPECT_EQ(s.height.width, 64);
    EXPECT_EQ(s.height.height, 64);
    for (float h : s.height.data) EXPECT_EQ(h, 0.0f);
    EXPECT_FLOAT_EQ(s.depth, 0.1f);
    EXPECT_TRUE(s.ambient.isConstant());
    EXPECT_EQ(s.ambient.image.data, (std::vector<float>{0, 0, 0}));
    EXPECT_EQ(s.diffuse_model, DiffuseModel::Lambert);
    EXPECT_EQ(s.diffuse.image.data, (std::vector<float>{0.5f, 0.5f, 0.5f, 0.0f}));
    EXPECT_EQ(s.specular_model, SpecularModel::None);
    EXPECT_EQ(s.specular.image.data, (std::vector<float>{0.04f, 0.04f, 0.04f, 0.3f}));
    EXPECT_EQ(s.light_intensity, 1.0f);
    EXPECT_TRUE(s.shadows);
    EXPECT_EQ(s.bounces, 0);
    EXPECT_EQ(s.bounce_samples, 16);
    EXPECT_FALSE(s.tiled);
    EXPECT_EQ(s.base, BaseShape::Plane);
    EXPECT_EQ(s.base_params, json::object());
    EXPECT_EQ(s.btf.resolution, 64);
    EXPECT_EQ(s.btf.spp, 4);
    EXPECT_EQ(s.btf.components, (std::array<int, 3>{16, 4, 4}));
    EXPECT_EQ(s.btf.border, BorderMode::Average);
    EXPECT_EQ(s.btf.mean, MeanMode::Direct);
    EXPECT_EQ(s.btf.seed, 0u);
    // Every key is spelled out in the effective JSON.
    for (const char* key : {"version", "name", "height", "depth", "ambient", "diffuse", "specular",
                            "light", "shadows", "interreflection", "tiled", "base", "btf"})
        EXPECT_TRUE(s.json.contains(key)) << key;
    EXPECT_EQ(s.json.at("btf").size(), 7u);
    EXPECT_EQ(s.btf.storage, PackageStorage::Compact);
    EXPECT_EQ(s.json.at("height").at("level"), 0.0);
    // The specular default follows the model: a shininess for Blinn-Phong.
    const Scene bp = sceneFromJson(minimal(), {}, {"specular.model=blinn-phong"});
    EXPECT_FLOAT_EQ(bp.specular.image.data[3], 32.0f);
}

TEST(Scene, OverridesSetNestedKeysParseJsonAndCreatePaths) {
    const fs::path stones = test::sourcePath("scenes/stones.json");
    const Scene s = loadScene(
        stones, {"btf.spp=16", "btf.components=[8,2,2]", "diffuse.model=lambert",
                 "interreflection.bounces=2", "height.size=64", "name=small stones", "tiled=true"});
    EXPECT_EQ(s.btf.spp, 16);
    EXPECT_EQ(s.btf.components, (std::array<int, 3>{8, 2, 2}));
    EXPECT_EQ(s.diffuse_model, DiffuseModel::Lambert);
    EXPECT_EQ(s.bounces, 2);
    EXPECT_EQ(s.height.width, 64);
    EXPECT_EQ(s.diffuse.image.width, 64);  // the albedo generator follows the height map
    EXPECT_EQ(s.name, "small stones");
    EXPECT_TRUE(s.tiled);
    EXPECT_EQ(s.json.at("btf").at("spp"), 16);

    // The thesis's preset notation, and an array element by index.
    EXPECT_EQ(sceneFromJson(minimal(), {}, {"btf.components=8/2/2"}).btf.components,
              (std::array<int, 3>{8, 2, 2}));
    json doc = minimal();
    applyOverride(doc, "btf.components=[16,4,4]");
    applyOverride(doc, "btf.components.1=7");
    EXPECT_EQ(doc.at("btf").at("components"), json::array({16, 7, 4}));
    // A whole texture slot as JSON.
    const Scene v = sceneFromJson(minimal(), {}, {R"(ambient={"value":[0.1,0.2,0.3]})"});
    EXPECT_FLOAT_EQ(v.ambient.image.data[2], 0.3f);

    // Wrong type after parsing, unknown key, malformed assignments, paths through values.
    expectRefused(minimal(), {"btf.spp", "abc"}, {}, {"btf.spp=abc"});
    expectRefused(minimal(), {"unknown key 'btf.sp'"}, {}, {"btf.sp=16"});
    expectRefused(minimal(), {"override 'novalue'"}, {}, {"novalue"});
    expectRefused(minimal(), {"override 'depth.x=1'", "depth"}, {}, {"depth=0.2", "depth.x=1"});
    expectRefused(minimal(), {"override 'a..b=1'"}, {}, {"a..b=1"});
}

TEST(Scene, UnknownKeysAreRefusedNamingTheKeyAndTheKnownOnes) {
    expectRefused(with(minimal(), "colour=1"), {"unknown key 'colour'", "known:", "depth"});
    expectRefused(with(minimal(), "btf.sp=16"), {"unknown key 'btf.sp'", "spp", "resolution"});
    expectRefused(with(minimal(), "light.power=2"), {"unknown key 'light.power'", "intensity"});
    expectRefused(with(minimal(), "diffuse.albedo=1"), {"unknown key 'diffuse.albedo'"});
    expectRefused(with(minimal(), "base.radius=1"), {"unknown key 'base.radius'", "params"});
    expectRefused(with(minimal(), R"(ambient={"value":[0,0,0],"size":4})"),
                  {"unknown key 'ambient.size'"});
    expectRefused(with(minimal(), R"(height={"generator":"stones","gapp":0.1})"),
                  {"unknown key 'height.gapp'", "stones", "gap"});
    // Base parameters are the base surface's (core/base_surface.h), checked at load.
    expectRefused(with(minimal(), R"(base={"shape":"torus","params":{"R":2}})"),
                  {"base.params.R", "unknown key", "major_radius"});
    const Scene s = sceneFromJson(
        with(with(minimal(), "tiled=true"), R"(base={"shape":"torus","params":{"repeat":[4,2]}})"),
        {});
    EXPECT_EQ(s.base, BaseShape::Torus);
    EXPECT_EQ(s.base_params.at("repeat"), json({4, 2}));
    EXPECT_EQ(s.base_params.at("major_radius"), 1.0);  // default filled in
}

TEST(Scene, WrongTypesBadEnumsAndRangesNameTheKey) {
    const std::vector<std::pair<std::string, std::vector<std::string>>> cases = {
        {"depth=\"deep\"", {"depth", "number"}},
        {"depth=-0.1", {"depth", ">= 0"}},
        {"shadows=1", {"shadows", "true or false"}},
        {"tiled=\"yes\"", {"tiled"}},
        {"name=5", {"name", "string"}},
        {"light.intensity=-1", {"light.intensity"}},
        {"light=3", {"light", "object"}},
        {"interreflection.bounces=-1", {"interreflection.bounces"}},
        {"interreflection.samples=0", {"interreflection.samples"}},
        {"interreflection.samples=2.5", {"interreflection.samples", "integer"}},
        {"diffuse.model=phong", {"diffuse.model", "'phong'", "oren-nayar"}},
        {"specular.model=ward", {"specular.model", "'ward'", "cook-torrance"}},
        {"base.shape=cube", {"base.shape", "'cube'"}},
        {"base.params=3", {"base.params", "object"}},
        {"btf.resolution=48", {"btf.resolution", "power of two"}},
        {"btf.resolution=4", {"btf.resolution"}},
        {"btf.spp=0", {"btf.spp"}},
        {"btf.spp=1.5", {"btf.spp", "integer"}},
        {"btf.components=[16,-1,4]", {"btf.components"}},
        {"btf.components=[16,4]", {"btf.components"}},
        {"btf.components=16/4", {"btf.components", "16/4"}},
        {"btf.components=16/a/4", {"btf.components"}},
        {"btf.border=impute-0", {"btf.border", "impute-N"}},
        {"btf.border=fill", {"btf.border", "'fill'"}},
        {"btf.mean=fitted", {"btf.mean", "'fitted'"}},
        {"btf.seed=-3", {"btf.seed"}},
        {"version=2", {"version", "2"}},
        {"height.generator=mountains", {"height.generator", "unknown generator 'mountains'"}},
        {"height.generator=stones-albedo", {"height.generator", "stones-albedo"}},
        {R"(height={"generator":"plane","size":0})", {"height.size"}},
        {R"(height={"generator":"plane","size":[8,8,8]})", {"height.size"}},
        {R"(height={"generator":"plane","level":2})", {"height.level", "2"}},
        {R"(height={"generator":"stones","stones":0.5})", {"height.stones", "integer"}},
        {"height.level=0.5", {"height", "texture slot"}},
        {R"(height={"value":[0.5]})", {"height", "2x2"}},
        {R"(ambient={"value":[0.1,0.2]})", {"ambient.value"}},
        {R"(ambient={"value":[-0.1]})", {"ambient", "negative"}},
        {R"(ambient={"file":"a.png","value":[1]})", {"ambient", "texture slot"}},
        {R"(ambient={})", {"ambient", "texture slot"}},
        {R"(diffuse.map={"generator":"wood","size":32})", {"diffuse.map", "32x32", "64x64"}},
        {R"(height={"generator":"text","text":"é"})", {"height.text", "font"}},
    };
    for (const auto& [assignment, parts] : cases) {
        SCOPED_TRACE(assignment);
        expectRefused(with(minimal(), assignment), parts);
    }
    json no_version = minimal();
    no_version.erase("version");
    expectRefused(no_version, {"version", "missing"});
    expectRefused(json::array({1}), {"JSON object"});
}

TEST(Scene, MapAlphaRangesFollowTheModels) {
    // Oren-Nayar sigma in [0, pi/2]; ignored (not checked) with Lambert.
    expectRefused(with(with(minimal(), "diffuse.model=oren-nayar"),
                       "diffuse.map={\"value\":[0.5,0.5,0.5,2]}"),
                  {"diffuse.map", "sigma"});
    EXPECT_NO_THROW(sceneFromJson(with(minimal(), "diffuse.map={\"value\":[0.5,0.5,0.5,2]}"), {}));
    // Cook-Torrance needs m > 0 (a 3-value map gets A = 0); Blinn-Phong needs s >= 0.
    expectRefused(with(with(minimal(), "specular.model=cook-torrance"),
                       "specular.map={\"value\":[0.04,0.04,0.04]}"),
                  {"specular.map", "m = 0"});
    EXPECT_NO_THROW(sceneFromJson(with(with(minimal(), "specular.model=blinn-phong"),
                                       "specular.map={\"value\":[0.04,0.04,0.04]}"),
                                  {}));
    expectRefused(with(with(minimal(), "specular.model=blinn-phong"),
                       "specular.map={\"value\":[0.04,0.04,0.04,-1]}"),
                  {"specular.map", "s = -1"});
}

TEST(Scene, SceneFilesAndErrorsNameTheFile) {
    const fs::path dir = test::tempDir("scene_files");
    const std::string missing = test::errorOf([&] { loadScene(dir / "none.json"); });
    EXPECT_NE(missing.find("none.json"), std::string::npos) << missing;
    {
        std::ofstream f(dir / "broken.json");
        f << "{\"version\": 1,\n \"depth\": }\n";
    }
    const std::string broken = test::errorOf([&] { loadScene(dir / "broken.json"); });
    EXPECT_NE(broken.find("broken.json"), std::string::npos) << broken;
    EXPECT_NE(broken.find("invalid JSON"), std::string::npos) << broken;
    {
        std::ofstream f(dir / "typo.json");
        f << R"({"version": 1, "btf": {"sp": 16}})";
    }
    const std::string typo = test::errorOf([&] { loadScene(dir / "typo.json"); });
    EXPECT_EQ(
        typo.rfind("scene " + (dir / "typo.json").string() + ": unknown key 'btf.sp' (known: ", 0),
        0u)
        << typo;
}

TEST(Scene, TextureFilesLoadFromPngAndExr) {
    const fs::path dir = test::tempDir("scene_textures");
    const Image height = pattern(16, 12, 1);
    const Image albedo = pattern(16, 12, 4);
    writeFile(dir / "h8.png", height, OIIO::TypeDesc::UINT8);
    writeFile(dir / "h16.png", height, OIIO::TypeDesc::UINT16);
    writeFile(dir / "h.exr", height, OIIO::TypeDesc::FLOAT);
    writeFile(dir / "d.png", albedo, OIIO::TypeDesc::UINT8);
    writeFile(dir / "d.exr", albedo, OIIO::TypeDesc::FLOAT);
    // 8 and 16 bits: within half a quantisation step (plus float slack) of the source.
    const std::pair<const char*, double> heights[] = {
        {"h8.png", 0.5 / 255 + 1e-6}, {"h16.png", 0.5 / 65535 + 1e-6}, {"h.exr", 0.0}};
    for (const auto& [file, tolerance] : heights) {
        SCOPED_TRACE(file);
        json doc = minimal();
        doc["btf"]["storage"] = "float";  // the values as read: compact storage rounds them
        doc["height"] = {{"file", file}};
        doc["diffuse"] = {{"model", "oren-nayar"}, {"map", {{"file", "d.png"}}}};
        doc["specular"] = {{"model", "cook-torrance"},
                           {"map", {{"file", fs::absolute(dir / "d.exr").string()}}}};
        const Scene s = sceneFromJson(doc, dir);
        ASSERT_EQ(s.height.width, 16);
        ASSERT_EQ(s.height.height, 12);
        for (size_t i = 0; i < height.data.size(); ++i)
            ASSERT_NEAR(s.height.data[i], height.data[i], tolerance) << i;
        for (size_t i = 0; i < albedo.data.size(); ++i) {
            ASSERT_NEAR(s.diffuse.image.data[i], albedo.data[i], 0.5 / 255 + 1e-6) << i;
            ASSERT_EQ(s.specular.image.data[i], albedo.data[i]) << i;  // float EXR: exact
        }
        // Files are stored absolute, so the effective scene loads from anywhere.
        expectSameScene(s, sceneFromJson(s.json, fs::temp_directory_path()));
    }
}

TEST(Scene, TextureChannelsConvertAsDocumented) {
    const fs::path dir = test::tempDir("scene_channels");
    Image rgb(4, 4, 3);
    for (size_t t = 0; t < rgb.texelCount(); ++t) {
        rgb.data[3 * t] = 0.2f, rgb.data[3 * t + 1] = 0.6f, rgb.data[3 * t + 2] = 1.0f;
    }
    Image grey_alpha(4, 4, 2);
    for (size_t t = 0; t < grey_alpha.texelCount(); ++t) {
        grey_alpha.data[2 * t] = 0.25f, grey_alpha.data[2 * t + 1] = 0.5f;
    }
    writeFile(dir / "rgb.exr", rgb, OIIO::TypeDesc::FLOAT);
    writeFile(dir / "ga.exr", grey_alpha, OIIO::TypeDesc::FLOAT);
    json doc = minimal();
    doc["btf"]["storage"] = "float";  // the values as converted: compact storage rounds them
    doc["height"] = {{"file", "rgb.exr"}};
    doc["ambient"] = {{"file", "ga.exr"}};
    doc["diffuse"] = {{"model", "oren-nayar"}, {"map", {{"file", "ga.exr"}}}};
    doc["specular"] = {{"model", "blinn-phong"}, {"map", {{"file", "rgb.exr"}}}};
    const Scene s = sceneFromJson(doc, dir);
    // Height: Rec. 709 luminance of RGB.
    EXPECT_FLOAT_EQ(s.height.at(1, 1), 0.2126f * 0.2f + 0.7152f * 0.6f + 0.0722f * 1.0f);
    // RGB slot from grey + alpha: grey replicated, alpha dropped.
    EXPECT_EQ(s.ambient.image.channels, 3);
    EXPECT_FLOAT_EQ(s.ambient.image.at(2, 2, 2), 0.25f);
    // RGBA slot from grey + alpha: alpha kept as A; from RGB: A = 0.
    EXPECT_FLOAT_EQ(s.diffuse.image.at(0, 3, 0), 0.25f);
    EXPECT_FLOAT_EQ(s.diffuse.image.at(0, 3, 3), 0.5f);
    EXPECT_FLOAT_EQ(s.specular.image.at(3, 0, 1), 0.6f);
    EXPECT_FLOAT_EQ(s.specular.image.at(3, 0, 3), 0.0f);
}

TEST(Scene, BadTextureFilesAreRefusedNamingTheFile) {
    const fs::path dir = test::tempDir("scene_bad_textures");
    writeFile(dir / "h.exr", pattern(16, 16, 1), OIIO::TypeDesc::FLOAT);
    writeFile(dir / "small.png", pattern(8, 8, 3), OIIO::TypeDesc::UINT8);
    Image nan = pattern(16, 16, 4);
    nan.at(5, 7, 1) = std::numeric_limits<float>::quiet_NaN();
    writeFile(dir / "nan.exr", nan, OIIO::TypeDesc::FLOAT);
    Image tall = pattern(16, 16, 1);
    tall.at(3, 2) = 1.5f;
    writeFile(dir / "tall.exr", tall, OIIO::TypeDesc::FLOAT);
    {
        std::ofstream junk(dir / "junk.png");
        junk << "not an image";
    }
    json doc = minimal();
    doc["height"] = {{"file", "h.exr"}};
    auto slot = [&](const std::string& key, const std::string& file) {
        return with(doc, key + "={\"file\":\"" + file + "\"}");
    };
    expectRefused(slot("diffuse.map", "small.png"),
                  {"diffuse.map: texture 'small.png' is 8x8 but the height map is 16x16"}, dir);
    expectRefused(slot("diffuse.map", "nan.exr"),
                  {"diffuse.map", "nan.exr", "non-finite", "(5, 7)"}, dir);
    expectRefused(slot("ambient", "nothere.png"), {"ambient.file", "nothere.png"}, dir);
    expectRefused(slot("specular.map", "junk.png"), {"specular.map.file", "junk.png"}, dir);
    expectRefused(slot("height", "tall.exr"), {"height", "tall.exr", "1.5", "[0, 1]"}, dir);
    // Relative paths resolve against the scene file's folder, not the working directory.
    expectRefused(doc, {"height.file", "h.exr"}, fs::temp_directory_path() / "elsewhere");
}

TEST(Scene, TextureSamplesBilinearlyOnTheHeightGrid) {
    // 3 x 2 texture, 1 channel: texel (i, j) at u = i / 2, v = 1 - j.
    Texture t;
    t.image = Image(3, 2, 1);
    const float values[6] = {0, 1, 4, 10, 20, 50};  // row 0 (v = 1), row 1 (v = 0)
    std::copy(values, values + 6, t.image.data.begin());
    auto at = [&](float u, float v, bool tiled) {
        float out = -1.0f;
        t.sample(u, v, tiled, &out);
        return out;
    };
    // Float interpolation of small integers: exact up to rounding of the weights.
    const float eps = 1e-5f;
    for (int j = 0; j < 2; ++j)
        for (int i = 0; i < 3; ++i)
            EXPECT_NEAR(at(float(i) / 2.0f, 1.0f - float(j), false), t.image.at(i, j), eps);
    EXPECT_NEAR(at(0.25f, 1.0f, false), 0.5f, eps);                      // between texels 0 and 1
    EXPECT_NEAR(at(0.0f, 0.5f, false), 5.0f, eps);                       // between rows
    EXPECT_NEAR(at(0.75f, 0.5f, false), (1 + 4 + 20 + 50) / 4.0f, eps);  // cell centre
    EXPECT_NEAR(at(-3.0f, 2.0f, false), 0.0f, eps);                      // clamped to the corner
    EXPECT_NEAR(at(1.5f, -1.0f, false), 50.0f, eps);

    // Tiled: texel i at u = i / 3, row j at v = 1 - j / 2, period 1.
    for (int j = 0; j < 2; ++j)
        for (int i = 0; i < 3; ++i)
            EXPECT_NEAR(at(float(i) / 3.0f, 1.0f - float(j) / 2.0f, true), t.image.at(i, j), eps);
    EXPECT_NEAR(at(5.0f / 6.0f, 1.0f, true), (4 + 0) / 2.0f, eps);  // wraps to texel 0
    EXPECT_NEAR(at(1.0f + 1.0f / 3.0f, 1.0f, true), 1.0f, eps);     // period 1
    EXPECT_NEAR(at(-1.0f / 3.0f, 1.0f, true), 4.0f, eps);
    EXPECT_NEAR(at(0.0f, 0.25f, true), (10 + 0) / 2.0f, eps);  // v wraps to row 0

    Texture c;
    c.image = Image(1, 1, 3, 0.25f);
    float rgb[3];
    c.sample(0.3f, 0.9f, false, rgb);
    EXPECT_EQ(rgb[2], 0.25f);
    c.sample(7.3f, -2.0f, true, rgb);
    EXPECT_EQ(rgb[0], 0.25f);
}

}  // namespace
}  // namespace btf
