// Package EXR I/O: one multi-part OpenEXR file, written atomically, read strictly.
#include "core/package_internal.h"

#include "core/atomic_file.h"
#include "core/error.h"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <charconv>
#include <sstream>

namespace btf {

void writePackage(const std::filesystem::path& path, const Package& package) {
    const std::string where = "package " + path.string();
    validatePackage(package, where);
    const PackageInfo& info = package.info;

    Image fit_image;
    if (package.mean_fit) fit_image = meanFitImage(*package.mean_fit);
    const auto parts = partsOf(package, &fit_image);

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
    OIIO::ImageSpec& head = specs.front();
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
    head.attribute("btf:border", info.border);
    head.attribute("btf:mean", info.mean);
    head.attribute("btf:scene", info.scene_json);
    head.attribute("btf:seed", std::to_string(info.seed));
    head.attribute("btf:depth", info.depth);
    head.attribute("btf:tiled", int(info.tiled));
    head.attribute("btf:shadows", int(info.shadows));
    head.attribute("btf:light_intensity", info.light_intensity);
    head.attribute("btf:diffuse_model", info.diffuse_model);
    head.attribute("btf:specular_model", info.specular_model);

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
                                      const std::string& where) {
    const OIIO::ParamValue* p = spec.find_attribute(name);
    if (!p) throw Error(where + ": missing attribute " + name);
    return p;
}

int intAttribute(const OIIO::ImageSpec& spec, const std::string& name, const std::string& where) {
    const OIIO::ParamValue* p = findAttribute(spec, name, where);
    if (p->type() != OIIO::TypeDesc::INT)
        throw Error(where + ": attribute " + name + " has type " + p->type().c_str() +
                    ", expected int");
    return p->get_int();
}

float floatAttribute(const OIIO::ImageSpec& spec, const std::string& name,
                     const std::string& where) {
    const OIIO::ParamValue* p = findAttribute(spec, name, where);
    if (p->type() != OIIO::TypeDesc::FLOAT)
        throw Error(where + ": attribute " + name + " has type " + p->type().c_str() +
                    ", expected float");
    return p->get_float();
}

std::string stringAttribute(const OIIO::ImageSpec& spec, const std::string& name,
                            const std::string& where) {
    const OIIO::ParamValue* p = findAttribute(spec, name, where);
    if (p->type() != OIIO::TypeDesc::STRING)
        throw Error(where + ": attribute " + name + " has type " + p->type().c_str() +
                    ", expected string");
    return p->get_string();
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

}  // namespace

Package readPackage(const std::filesystem::path& path) {
    const std::string where = "package " + path.string();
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

    Package package;
    PackageInfo& info = package.info;
    const OIIO::ImageSpec head = in->spec(0, 0);
    info.format_version = intAttribute(head, "btf:format_version", where);
    if (info.format_version != kPackageFormatVersion)
        throw Error(where + ": btf:format_version is " + std::to_string(info.format_version) +
                    ", this build reads " + std::to_string(kPackageFormatVersion));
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
    {
        const std::string text = stringAttribute(head, "btf:level_components", where);
        std::stringstream stream(text);
        std::string level;
        while (std::getline(stream, level, ';')) {
            const std::vector<int> v = parseInts(level, where + ": btf:level_components");
            if (v.size() != 3)
                throw Error(where + ": btf:level_components is \"" + text +
                            "\", expected Y,Cb,Cr per level");
            info.level_components.push_back({v[0], v[1], v[2]});
        }
    }
    info.border = stringAttribute(head, "btf:border", where);
    info.mean = stringAttribute(head, "btf:mean", where);
    info.scene_json = stringAttribute(head, "btf:scene", where);
    {
        const std::string text = stringAttribute(head, "btf:seed", where);
        const auto r = std::from_chars(text.data(), text.data() + text.size(), info.seed);
        if (text.empty() || r.ec != std::errc() || r.ptr != text.data() + text.size())
            throw Error(where + ": attribute btf:seed is \"" + text + "\", not an integer");
    }
    info.depth = floatAttribute(head, "btf:depth", where);
    info.tiled = boolAttribute(head, "btf:tiled", where);
    info.shadows = boolAttribute(head, "btf:shadows", where);
    info.light_intensity = floatAttribute(head, "btf:light_intensity", where);
    info.diffuse_model = stringAttribute(head, "btf:diffuse_model", where);
    info.specular_model = stringAttribute(head, "btf:specular_model", where);

    Image fit_image;
    const auto target = [&](const std::string& name) -> Image* {
        if (name == "eigen") return &package.eigen;
        if (name == "weight") return &package.weight;
        if (name == "mean") return &package.mean;
        if (name == "mean_fit") return &fit_image;
        if (name == "index") return &package.index;
        if (name == "index_weight") return &package.index_weight;
        if (name == "projection") return &package.projection;
        if (name == "relief") return &package.relief;
        if (name == "ambient") return &package.ambient;
        if (name == "diffuse") return &package.diffuse;
        if (name == "specular") return &package.specular;
        return nullptr;
    };
    std::vector<std::string> seen;
    OIIO::ROI display;
    for (int s = 0; in->seek_subimage(s, 0); ++s) {
        const OIIO::ImageSpec& spec = in->spec();
        const std::string name = spec.get_string_attribute("oiio:subimagename");
        Image* image = target(name);
        if (!image)
            throw Error(where + ": unexpected part " + std::to_string(s) + " '" + name + "'");
        if (std::find(seen.begin(), seen.end(), name) != seen.end())
            throw Error(where + ": part '" + name + "' appears twice");
        seen.push_back(name);
        const OIIO::ROI full(spec.full_x, spec.full_x + spec.full_width, spec.full_y,
                             spec.full_y + spec.full_height);
        if (s == 0) display = full;
        if (full != display)
            throw Error(where + ": part '" + name + "' has its own display window");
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
                            "' where " + (c < 4 ? rgba[c] : std::string("no channel")) +
                            " belongs");
        *image = Image(spec.width, spec.height, spec.nchannels);
        if (!in->read_image(s, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, image->data.data())) {
            std::string message = in->geterror();
            std::replace(message.begin(), message.end(), '\n', ' ');
            throw Error(where + ": part '" + name +
                        "' cannot be read (truncated or corrupt?): " + message);
        }
    }
    for (const char* name : kPartNames) {
        const bool optional = std::string(name) == "mean_fit";
        if (!optional && std::find(seen.begin(), seen.end(), name) == seen.end())
            throw Error(where + ": missing part '" + name + "'");
    }
    if (std::find(seen.begin(), seen.end(), "mean_fit") != seen.end()) {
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
