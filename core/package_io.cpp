// Package EXR I/O: one multi-part OpenEXR file, written atomically, read strictly.
#include "core/package_internal.h"

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/names.h"

#include <OpenImageIO/imageio.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <charconv>
#include <iterator>
#include <memory>
#include <optional>
#include <sstream>
#include <tuple>

namespace btf {
namespace {

// One spec per part; they share one display window, the union of the data windows.
std::vector<OIIO::ImageSpec> partSpecs(
    const std::vector<std::pair<std::string, const Image*>>& parts) {
    int full_w = 1, full_h = 1;
    for (const auto& part : parts) {
        full_w = std::max(full_w, part.second->width);
        full_h = std::max(full_h, part.second->height);
    }
    std::vector<OIIO::ImageSpec> specs;
    for (const auto& [name, image] : parts) {
        OIIO::ImageSpec spec(image->width, image->height, image->channels, OIIO::TypeDesc::FLOAT);
        spec.channelnames = image->channels == 4 ? std::vector<std::string>{"R", "G", "B", "A"}
                                                 : std::vector<std::string>{"R", "G", "B"};
        spec.alpha_channel = -1;  // A is data, never an opacity to premultiply by
        spec.full_x = spec.full_y = 0;
        spec.full_width = full_w;
        spec.full_height = full_h;
        spec.attribute("oiio:subimagename", name);
        // Lossless, so the round trip is bit-exact.
        spec.attribute("compression", "zip");
        specs.push_back(spec);
    }
    return specs;
}

void writeHeader(OIIO::ImageSpec& head, const PackageInfo& info) {
    head.attribute("btf:format_version", info.format_version);
    head.attribute("btf:directions", info.direction_set);
    head.attribute("btf:color", info.color_space);
    head.attribute("btf:resolution", info.resolution);
    head.attribute("btf:levels", info.levels());
    head.attribute("btf:level_sizes", joinInts(info.level_sizes.data(), info.level_sizes.size()));
    head.attribute("btf:components", joinInts(info.components.data(), 3));
    head.attribute("btf:requested_components", joinInts(info.requested_components.data(), 3));
    std::string level_components;
    for (size_t k = 0; k < info.level_components.size(); ++k) {
        if (k) level_components += ';';
        level_components += joinInts(info.level_components[k].data(), 3);
    }
    head.attribute("btf:level_components", level_components);
    head.attribute("btf:border", borderName(info.border, info.impute_passes));
    head.attribute("btf:mean", toString(info.mean));
    head.attribute("btf:scene", info.scene_json);
    head.attribute("btf:seed", std::to_string(info.seed));
    head.attribute("btf:depth", info.depth);
    head.attribute("btf:tiled", int(info.tiled));
    head.attribute("btf:shadows", int(info.shadows));
    head.attribute("btf:light_intensity", info.light_intensity);
    head.attribute("btf:diffuse_model", toString(info.diffuse_model));
    head.attribute("btf:specular_model", toString(info.specular_model));
    head.attribute("btf:base_shape", toString(info.base_shape));
    head.attribute("btf:base_params", info.base_params);
    if (!info.content_hash.empty()) head.attribute("btf:content_hash", info.content_hash);
}

}  // namespace

void writePackage(const std::filesystem::path& path, const Package& package) {
    const std::string where = "package " + path.string();
    validatePackage(package, where);
    Image fit_image;
    if (package.mean_fit) fit_image = meanFitImage(*package.mean_fit);
    const auto parts = partsOf(package, &fit_image);
    std::vector<OIIO::ImageSpec> specs = partSpecs(parts);
    writeHeader(specs.front(), package.info);

    AtomicFile file(path);
    const std::string temp = file.tempPath().string();
    auto out = OIIO::ImageOutput::create(temp);
    if (!out) throw Error(where + ": cannot create an EXR writer: " + OIIO::geterror());
    if (!out->supports("multiimage"))
        throw Error(where + ": the writer for this extension has no multi-part support");
    if (!out->open(temp, int(specs.size()), specs.data()))
        throw Error(where + ": cannot open for writing: " + out->geterror());
    for (size_t i = 0; i < parts.size(); ++i) {
        if (i > 0 && !out->open(temp, specs[i], OIIO::ImageOutput::AppendSubimage))
            throw Error(where + ": cannot start part '" + parts[i].first + "': " + out->geterror());
        if (!out->write_image(OIIO::TypeDesc::FLOAT, parts[i].second->data.data()))
            throw Error(where + ": cannot write part '" + parts[i].first + "': " + out->geterror());
    }
    if (!out->close()) throw Error(where + ": cannot finish writing: " + out->geterror());
    out.reset();
    file.commit();
}

namespace {

// Attribute readers: missing or mistyped -> one line naming the attribute.
const OIIO::ParamValue* findAttribute(const OIIO::ImageSpec& spec, const std::string& name,
                                      const std::string& where, OIIO::TypeDesc type,
                                      const char* type_name) {
    const OIIO::ParamValue* p = spec.find_attribute(name);
    if (!p) throw Error(where + ": missing attribute " + name);
    if (p->type() != type)
        throw Error(where + ": attribute " + name + " has type " + p->type().c_str() +
                    ", expected " + type_name);
    return p;
}

int intAttribute(const OIIO::ImageSpec& spec, const std::string& name, const std::string& where) {
    return findAttribute(spec, name, where, OIIO::TypeDesc::INT, "int")->get_int();
}

float floatAttribute(const OIIO::ImageSpec& spec, const std::string& name,
                     const std::string& where) {
    return findAttribute(spec, name, where, OIIO::TypeDesc::FLOAT, "float")->get_float();
}

std::string stringAttribute(const OIIO::ImageSpec& spec, const std::string& name,
                            const std::string& where) {
    return findAttribute(spec, name, where, OIIO::TypeDesc::STRING, "string")->get_string();
}

bool boolAttribute(const OIIO::ImageSpec& spec, const std::string& name, const std::string& where) {
    const int v = intAttribute(spec, name, where);
    if (v != 0 && v != 1) throw Error(where + ": attribute " + name + " is not 0 or 1");
    return v == 1;
}

std::array<int, 3> tripleAttribute(const OIIO::ImageSpec& spec, const std::string& name,
                                   const std::string& where) {
    const std::string text = stringAttribute(spec, name, where);
    const std::vector<int> v = parseInts(text, where + ": attribute " + name);
    if (v.size() != 3)
        throw Error(where + ": attribute " + name + " is \"" + text + "\", expected 3 counts");
    return {v[0], v[1], v[2]};
}

// A string attribute naming a value of E (core/names.h).
template <typename E>
E enumAttribute(const OIIO::ImageSpec& spec, const std::string& name, const std::string& where) {
    const std::string text = stringAttribute(spec, name, where);
    const std::optional<E> value = parseName<E>(text);
    if (!value)
        throw Error(where + ": " + name + " is \"" + text + "\", expected " + nameList<E>(" or "));
    return *value;
}

std::vector<std::array<int, 3>> levelComponentsAttribute(const OIIO::ImageSpec& head,
                                                         const std::string& where) {
    const std::string text = stringAttribute(head, "btf:level_components", where);
    std::vector<std::array<int, 3>> out;
    std::stringstream stream(text);
    std::string level;
    while (std::getline(stream, level, ';')) {
        const std::vector<int> v = parseInts(level, where + ": btf:level_components");
        if (v.size() != 3)
            throw Error(where + ": btf:level_components is \"" + text +
                        "\", expected Y,Cb,Cr per level");
        out.push_back({v[0], v[1], v[2]});
    }
    return out;
}

uint64_t seedAttribute(const OIIO::ImageSpec& head, const std::string& where) {
    const std::string text = stringAttribute(head, "btf:seed", where);
    uint64_t seed = 0;
    const auto r = std::from_chars(text.data(), text.data() + text.size(), seed);
    if (text.empty() || r.ec != std::errc() || r.ptr != text.data() + text.size())
        throw Error(where + ": attribute btf:seed is \"" + text + "\", not an integer");
    return seed;
}

// Packages without btf:base_shape carry their base only in btf:scene: read it from there
// ("plane" when the scene has none) so such packages still load.
void legacyBase(PackageInfo& info, const std::string& where) {
    const nlohmann::json scene = nlohmann::json::parse(info.scene_json, nullptr, false);
    if (scene.is_discarded()) throw Error(where + ": btf:scene is not valid JSON");
    if (!scene.is_object() || !scene.contains("base") || !scene["base"].is_object()) return;
    const nlohmann::json& base = scene["base"];
    const nlohmann::json shape = base.value("shape", nlohmann::json("plane"));
    const auto parsed =
        shape.is_string() ? parseName<BaseShape>(shape.get<std::string>()) : std::nullopt;
    if (!parsed)
        throw Error(where + ": btf:scene base.shape is " + shape.dump() + ", expected " +
                    nameList<BaseShape>(" or "));
    info.base_shape = *parsed;
    info.base_params = base.value("params", nlohmann::json::object()).dump();
}

void readSettings(const OIIO::ImageSpec& head, PackageInfo& info, const std::string& where) {
    const std::string border = stringAttribute(head, "btf:border", where);
    const auto parsed = parseBorder(border);
    if (!parsed)
        throw Error(where + ": btf:border is \"" + border + "\", expected " +
                    borderNameList(" or "));
    std::tie(info.border, info.impute_passes) = *parsed;
    info.mean = enumAttribute<MeanMode>(head, "btf:mean", where);
    info.scene_json = stringAttribute(head, "btf:scene", where);
    info.seed = seedAttribute(head, where);
    info.depth = floatAttribute(head, "btf:depth", where);
    info.tiled = boolAttribute(head, "btf:tiled", where);
    info.shadows = boolAttribute(head, "btf:shadows", where);
    info.light_intensity = floatAttribute(head, "btf:light_intensity", where);
    info.diffuse_model = enumAttribute<DiffuseModel>(head, "btf:diffuse_model", where);
    info.specular_model = enumAttribute<SpecularModel>(head, "btf:specular_model", where);
    if (head.find_attribute("btf:base_shape")) {
        info.base_shape = enumAttribute<BaseShape>(head, "btf:base_shape", where);
        info.base_params = stringAttribute(head, "btf:base_params", where);
    } else {
        legacyBase(info, where);
    }
    if (head.find_attribute("btf:content_hash"))
        info.content_hash = stringAttribute(head, "btf:content_hash", where);
}

PackageInfo readHeader(const OIIO::ImageSpec& head, const std::string& where) {
    PackageInfo info;
    info.format_version = intAttribute(head, "btf:format_version", where);
    checkFormatVersion(info.format_version, where);
    info.direction_set = stringAttribute(head, "btf:directions", where);
    info.color_space = stringAttribute(head, "btf:color", where);
    info.resolution = intAttribute(head, "btf:resolution", where);
    const int levels = intAttribute(head, "btf:levels", where);
    info.level_sizes =
        parseInts(stringAttribute(head, "btf:level_sizes", where), where + ": btf:level_sizes");
    if (int(info.level_sizes.size()) != levels)
        throw Error(where + ": btf:level_sizes lists " + std::to_string(info.level_sizes.size()) +
                    " levels, btf:levels is " + std::to_string(levels));
    info.components = tripleAttribute(head, "btf:components", where);
    info.requested_components = tripleAttribute(head, "btf:requested_components", where);
    info.level_components = levelComponentsAttribute(head, where);
    readSettings(head, info, where);
    return info;
}

std::unique_ptr<OIIO::ImageInput> openPackage(const std::filesystem::path& path,
                                              const std::string& where) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) throw Error(where + ": no such file");
    auto in = OIIO::ImageInput::open(path.string());
    if (!in) {
        std::string message = OIIO::geterror();
        std::replace(message.begin(), message.end(), '\n', ' ');
        throw Error(where + ": cannot open as OpenEXR: " + message);
    }
    if (std::string(in->format_name()) != "openexr")
        throw Error(where + ": is a " + in->format_name() + " file, not OpenEXR");
    return in;
}

// A part's storage as core/package.h lays it out: data window at (0, 0), 32-bit float,
// channels R, G, B[, A], the display window shared with the first part.
void checkPartSpec(const OIIO::ImageSpec& spec, const std::string& name, const OIIO::ROI& display,
                   const std::string& where) {
    const OIIO::ROI full(spec.full_x, spec.full_x + spec.full_width, spec.full_y,
                         spec.full_y + spec.full_height);
    if (full != display) throw Error(where + ": part '" + name + "' has its own display window");
    if (spec.x != 0 || spec.y != 0)
        throw Error(where + ": part '" + name + "' has a data window that does not start " +
                    "at (0, 0)");
    if (spec.format != OIIO::TypeDesc::FLOAT)
        throw Error(where + ": part '" + name + "' is stored as " + spec.format.c_str() +
                    ", expected 32-bit float");
    const std::vector<std::string> rgba{"R", "G", "B", "A"};
    for (int c = 0; c < spec.nchannels; ++c)
        if (c >= 4 || spec.channelnames[c] != rgba[c])
            throw Error(where + ": part '" + name + "' has channel '" + spec.channelnames[c] +
                        "' where " + (c < 4 ? rgba[c] : std::string("no channel")) + " belongs");
}

// Reads every part into `package` (mean_fit into `fit_image`); returns the names seen.
std::vector<std::string> readParts(OIIO::ImageInput& in, Package& package, Image& fit_image,
                                   const std::string& where) {
    std::vector<std::string> seen;
    OIIO::ROI display;
    for (int s = 0; in.seek_subimage(s, 0); ++s) {
        const OIIO::ImageSpec& spec = in.spec();
        const std::string name = spec.get_string_attribute("oiio:subimagename");
        const auto entry = std::find_if(std::begin(kParts), std::end(kParts),
                                        [&](const PartEntry& p) { return name == p.name; });
        if (entry == std::end(kParts))
            throw Error(where + ": unexpected part " + std::to_string(s) + " '" + name + "'");
        if (std::find(seen.begin(), seen.end(), name) != seen.end())
            throw Error(where + ": part '" + name + "' appears twice");
        seen.push_back(name);
        if (s == 0)
            display = OIIO::ROI(spec.full_x, spec.full_x + spec.full_width, spec.full_y,
                                spec.full_y + spec.full_height);
        checkPartSpec(spec, name, display, where);
        Image& image = entry->image ? package.*(entry->image) : fit_image;
        image = Image(spec.width, spec.height, spec.nchannels);
        if (!in.read_image(s, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, image.data.data())) {
            std::string message = in.geterror();
            std::replace(message.begin(), message.end(), '\n', ' ');
            throw Error(where + ": part '" + name +
                        "' cannot be read (truncated or corrupt?): " + message);
        }
    }
    return seen;
}

}  // namespace

Package readPackage(const std::filesystem::path& path) {
    const std::string where = "package " + path.string();
    const auto in = openPackage(path, where);
    Package package;
    package.info = readHeader(in->spec(0, 0), where);
    Image fit_image;
    const std::vector<std::string> seen = readParts(*in, package, fit_image, where);
    for (const PartEntry& part : kParts) {
        const bool present = std::find(seen.begin(), seen.end(), part.name) != seen.end();
        if (!present && part.image) throw Error(where + ": missing part '" + part.name + "'");
        if (!present || part.image) continue;
        if (fit_image.width != 4 || fit_image.height != 1 || fit_image.channels != 3)
            throw Error(where + ": part 'mean_fit' is " + std::to_string(fit_image.width) + "x" +
                        std::to_string(fit_image.height) + " with " +
                        std::to_string(fit_image.channels) + " channels, expected 4x1 with 3");
        package.mean_fit = meanFitFromImage(fit_image);
    }
    validatePackage(package, where);
    return package;
}

}  // namespace btf
