// Reading a package: one multi-part OpenEXR file, read strictly through OpenImageIO (the
// writer, on OpenEXR's own library, is core/package_write.cpp).
#include "core/package_internal.h"

#include "core/error.h"
#include "core/exr_header_check.h"
#include "core/limits.h"
#include "core/names.h"
#include "core/pixel_read.h"
#include "core/relief_map.h"

#include <Imath/half.h>
#include <OpenImageIO/imageio.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <iterator>
#include <memory>
#include <optional>
#include <sstream>
#include <tuple>

namespace btf {
namespace {

// The OpenImageIO type of an encoding's stored pixels (core/package_internal.h).
OIIO::TypeDesc storedType(PartEncoding encoding) {
    switch (storedPixel(encoding)) {
        case StoredPixel::Half:
            return OIIO::TypeDesc::HALF;
        case StoredPixel::Uint:
            return OIIO::TypeDesc::UINT;
        default:
            return OIIO::TypeDesc::FLOAT;
    }
}

// The header's direction set; a malformed btf:directions names the file, as validation does.
DirectionSet headerDirections(const PackageInfo& info, const std::string& where) {
    try {
        return info.directionSet();
    } catch (const Error& e) {
        throw Error(where + ": " + e.what());
    }
}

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
    if (head.find_attribute("btf:surface")) {
        const std::string surface = stringAttribute(head, "btf:surface", where);
        if (surface != "none")
            throw Error(where + ": btf:surface is \"" + surface +
                        "\", expected \"none\" or no "
                        "attribute");
        info.surface = false;
    }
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
    // version 1 has no storage attribute: every part is float
    if (info.format_version >= 2)
        info.storage = enumAttribute<PackageStorage>(head, "btf:storage", where);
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
    checkExrHeaders(path, where);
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

// The encoding part `name` declares (version 1: float), which must be the one the package's
// storage gives it; a compact colour map may be stored float, half or srgb8.
PartEncoding declaredEncoding(const OIIO::ImageSpec& spec, const std::string& name,
                              PackageInfo& info, const std::string& where) {
    if (info.format_version < 2) return PartEncoding::Float;
    const std::string text = spec.get_string_attribute("btf:encoding");
    const std::optional<PartEncoding> encoding = parseEncoding(text);
    if (!encoding)
        throw Error(where + ": part '" + name + "' has btf:encoding \"" + text +
                    "\", expected float, half, srgb8, unorm16 or unorm8");
    const int colour = name == "ambient" ? 0 : name == "diffuse" ? 1 : name == "specular" ? 2 : -1;
    if (colour >= 0 && info.storage == PackageStorage::Compact &&
        *encoding != PartEncoding::Unorm16) {
        // a compact colour map is stored float, half, srgb8 or unorm8 (colourMapEncoding)
        info.colour_encoding[size_t(colour)] = *encoding;
        return *encoding;
    }
    if (*encoding != partEncoding(info, name))
        throw Error(where + ": part '" + name + "' is stored " + text + ", btf:storage " +
                    toString(info.storage) + " stores it " +
                    encodingName(partEncoding(info, name)));
    return *encoding;
}

// A part's storage as core/package.h lays it out: data window at (0, 0), the pixel type of
// its encoding, channels R, G, B[, A] (a compact relief map R, G), the display window shared
// with the first part.
void checkPartSpec(const OIIO::ImageSpec& spec, const std::string& name, PartEncoding encoding,
                   const OIIO::ROI& display, const std::string& where) {
    const OIIO::ROI full(spec.full_x, spec.full_x + spec.full_width, spec.full_y,
                         spec.full_y + spec.full_height);
    if (full != display) throw Error(where + ": part '" + name + "' has its own display window");
    if (spec.x != 0 || spec.y != 0)
        throw Error(where + ": part '" + name + "' has a data window that does not start " +
                    "at (0, 0)");
    if (spec.format != storedType(encoding))
        throw Error(where + ": part '" + name + "' is stored as " + spec.format.c_str() +
                    ", expected " +
                    (encoding == PartEncoding::Float ? std::string("32-bit float")
                                                     : std::string(storedType(encoding).c_str())));
    const std::vector<std::string> rgba{"R", "G", "B", "A"};
    for (int c = 0; c < spec.nchannels; ++c)
        if (c >= 4 || spec.channelnames[c] != rgba[c])
            throw Error(where + ": part '" + name + "' has channel '" + spec.channelnames[c] +
                        "' where " + (c < 4 ? rgba[c] : std::string("no channel")) + " belongs");
    if (encoding == PartEncoding::Unorm16 && spec.nchannels != 2)
        throw Error(where + ": part '" + name + "' has " + std::to_string(spec.nchannels) +
                    " channels, a unorm16 relief map has 2 (height, cone ratio)");
}

[[noreturn]] void unreadable(OIIO::ImageInput& in, const std::string& name,
                             const std::string& where) {
    std::string message = in.geterror();
    std::replace(message.begin(), message.end(), '\n', ' ');
    throw Error(where + ": part '" + name + "' cannot be read (truncated or corrupt?): " + message);
}

// Part s decoded to the values it stores (core/package_storage.h). A compact relief map's
// slopes are derived from its heights as the synthesizer derives them.
Image readPart(OIIO::ImageInput& in, int s, const std::string& name, PartEncoding encoding,
               const PackageInfo& info, const std::string& where) {
    const OIIO::ImageSpec& spec = in.spec();
    const int channels = spec.nchannels;
    const int w = spec.width, h = spec.height;
    if (encoding == PartEncoding::Unorm16) {
        std::vector<uint32_t> codes(size_t(w) * size_t(h) * size_t(channels));
        if (!readPixels(in, s, OIIO::TypeDesc::UINT, codes.data())) unreadable(in, name, where);
        for (uint32_t code : codes)
            if (code > 65535)
                throw Error(where + ": part '" + name + "' holds code " + std::to_string(code) +
                            ", outside unorm16");
        if (w < 2 || h < 2) throw Error(where + ": part 'relief' is smaller than 2x2");
        Image height(w, h, 1);
        for (size_t t = 0; t < height.texelCount(); ++t)
            height.data[t] = unorm16Value(uint16_t(codes[t * 2]));
        Image relief = buildReliefSurface(height, info.depth, info.tiled).texels;
        for (size_t t = 0; t < height.texelCount(); ++t)
            relief.data[t * kReliefChannels + kReliefCone] =
                unorm16Value(uint16_t(codes[t * 2 + 1]));
        return relief;
    }
    Image raw(w, h, channels);
    if (!readPixels(in, s, OIIO::TypeDesc::FLOAT, raw.data.data())) unreadable(in, name, where);
    if (encoding != PartEncoding::Srgb8 && encoding != PartEncoding::Unorm8) return raw;
    for (size_t i = 0; i < raw.data.size(); ++i) {
        const float code = raw.data[i];
        if (!(code >= 0.0f && code <= 255.0f && code == std::floor(code)))
            throw Error(where + ": part '" + name + "' holds " + std::to_string(code) +
                        ", not an " + encodingName(encoding) + " code");
        const bool linear = encoding == PartEncoding::Unorm8 || (channels == 4 && i % 4 == 3);
        raw.data[i] = linear ? unorm8Value(int(code)) : srgb8Value(int(code));
    }
    return raw;
}

// Part s in its stored codes (PackageForm::Stored), refused where readPart refuses its values.
StoredTexels readStoredPart(OIIO::ImageInput& in, int s, const std::string& name,
                            PartEncoding encoding, const std::string& where) {
    const OIIO::ImageSpec& spec = in.spec();
    const size_t count = size_t(spec.width) * size_t(spec.height) * size_t(spec.nchannels);
    const auto refuse = [&](size_t i, const std::string& what) {
        throw Error(where + ": part '" + name + "' holds " + what + " at texel " +
                    std::to_string(i / size_t(spec.nchannels)));
    };
    // new[] without (): the buffers are written whole, not zero-filled first
    if (encoding == PartEncoding::Unorm16) {
        if (spec.width < 2 || spec.height < 2)
            throw Error(where + ": part 'relief' is smaller than 2x2");
        const std::unique_ptr<uint32_t[]> wide(new uint32_t[count]);
        if (!readPixels(in, s, OIIO::TypeDesc::UINT, wide.get())) unreadable(in, name, where);
        std::shared_ptr<uint16_t[]> codes(new uint16_t[count]);
        for (size_t i = 0; i < count; ++i) {
            if (wide[i] > 65535) refuse(i, "code " + std::to_string(wide[i]) + ", outside unorm16");
            codes[i] = uint16_t(wide[i]);
        }
        return {encoding, spec.width, spec.height, spec.nchannels,
                std::shared_ptr<const uint8_t[]>(codes, reinterpret_cast<uint8_t*>(codes.get()))};
    }
    std::shared_ptr<uint16_t[]> halves(new uint16_t[count]);
    if (!readPixels(in, s, OIIO::TypeDesc::HALF, halves.get())) unreadable(in, name, where);
    if (encoding == PartEncoding::Half) {
        for (size_t i = 0; i < count; ++i)
            if ((halves[i] & 0x7c00) == 0x7c00) refuse(i, "a non-finite value");
        return {encoding, spec.width, spec.height, spec.nchannels,
                std::shared_ptr<const uint8_t[]>(halves, reinterpret_cast<uint8_t*>(halves.get()))};
    }
    std::shared_ptr<uint8_t[]> codes(new uint8_t[count]);
    for (size_t i = 0; i < count; ++i) {
        const int code = halfBitsToCode(halves[i]);
        if (code < 0) {
            Imath::half h;
            h.setBits(halves[i]);
            refuse(i, std::to_string(float(h)) + ", not an " + encodingName(encoding) + " code");
        }
        codes[i] = uint8_t(code);
    }
    return {encoding, spec.width, spec.height, spec.nchannels, codes};
}

bool surfacePart(const std::string& name) {
    return name == "relief" || name == "ambient" || name == "diffuse" || name == "specular";
}

// A part's declared size against what the file can hold (core/limits.h), before allocating.
void checkPartBudget(const OIIO::ImageSpec& spec, const std::string& name, double file_bytes,
                     const std::string& where) {
    const double bytes =
        double(spec.width) * spec.height * spec.nchannels * double(spec.format.size());
    if (spec.width < 1 || spec.height < 1 || !fileCanHold(bytes, file_bytes))
        throw Error(where + ": part '" + name + "' claims " + std::to_string(spec.width) + "x" +
                    std::to_string(spec.height) + " with " + std::to_string(spec.nchannels) +
                    " channels, more than the file's size can hold (truncated or corrupt?)");
}

// Reads the wanted parts into `package` (mean_fit into `fit_image`), each decoded as it
// comes; returns the names seen (all of them, read or not).
std::vector<std::string> readParts(OIIO::ImageInput& in, Package& package, Image& fit_image,
                                   PackageParts wanted, PackageForm form, double file_bytes,
                                   const std::string& where) {
    std::vector<std::string> seen;
    OIIO::ROI display;
    for (int s = 0; in.seek_subimage(s, 0); ++s) {
        const OIIO::ImageSpec& spec = in.spec();
        const std::string name = spec.get_string_attribute("oiio:subimagename");
        const auto entry = std::find_if(std::begin(kParts), std::end(kParts),
                                        [&](const PartEntry& p) { return name == p.name; });
        if (entry == std::end(kParts) || !storedInFile(package.info, name))
            throw Error(where + ": unexpected part " + std::to_string(s) + " '" + name + "'");
        if (std::find(seen.begin(), seen.end(), name) != seen.end())
            throw Error(where + ": part '" + name + "' appears twice");
        seen.push_back(name);
        if (s == 0)
            display = OIIO::ROI(spec.full_x, spec.full_x + spec.full_width, spec.full_y,
                                spec.full_y + spec.full_height);
        const PartEncoding encoding = declaredEncoding(spec, name, package.info, where);
        checkPartSpec(spec, name, encoding, display, where);
        if (wanted == PackageParts::Surface && !surfacePart(name)) continue;
        checkPartBudget(spec, name, file_bytes, where);
        if (form == PackageForm::Stored && encoding != PartEncoding::Float) {
            package.stored[name] = readStoredPart(in, s, name, encoding, where);
            continue;
        }
        Image& image = entry->image ? package.*(entry->image) : fit_image;
        image = readPart(in, s, name, encoding, package.info, where);
    }
    return seen;
}

// A part's shape, from its stored texels or its image.
std::array<int, 3> shapeOf(const Package& p, const std::string& name, const Image& image) {
    const auto it = p.stored.find(name);
    if (it != p.stored.end()) return {it->second.width, it->second.height, it->second.channels};
    return {image.width, image.height, image.channels};
}

void checkShape(const std::array<int, 3>& shape, const std::string& name,
                const std::array<int, 3>& expected, const std::string& where) {
    if (shape != expected)
        throw Error(where + ": part '" + name + "' is " + std::to_string(shape[0]) + "x" +
                    std::to_string(shape[1]) + " with " + std::to_string(shape[2]) +
                    " channels, expected " + std::to_string(expected[0]) + "x" +
                    std::to_string(expected[1]) + " with " + std::to_string(expected[2]));
}

void checkFiniteValues(const Image& image, const std::string& name, const std::string& where) {
    const long bad = findNonFinite(image);
    if (bad >= 0)
        throw Error(where + ": part '" + name + "' holds a non-finite value at texel " +
                    std::to_string(bad / image.channels));
}

// The surface parts of a package read in stored form, as validateSurfacePackage checks them.
void validateStoredSurface(const Package& p, const std::string& where) {
    const std::array<int, 3> relief = shapeOf(p, "relief", p.relief);
    if (!kHeightSize.admits(relief[0]) || !kHeightSize.admits(relief[1]))
        throw Error(where + ": part 'relief' is " + std::to_string(relief[0]) + "x" +
                    std::to_string(relief[1]) + ", expected sides in " + rangeText(kHeightSize));
    const std::pair<const char*, const Image*> maps[] = {
        {"ambient", &p.ambient}, {"diffuse", &p.diffuse}, {"specular", &p.specular}};
    for (const auto& [name, image] : maps) {
        const std::array<int, 3> shape = shapeOf(p, name, *image);
        const int channels = image == &p.ambient ? 3 : 4;
        const bool one = shape[0] == 1 && shape[1] == 1;
        checkShape(shape, name, {one ? 1 : relief[0], one ? 1 : relief[1], channels}, where);
        checkFiniteValues(*image, name, where);
    }
}

// What validatePackage checks, for a package read in stored form: the header (through
// validateSurfacePackage on a 2 x 2 stand-in surface), the stored parts' shapes (their codes
// were checked while decoding) and the float parts' shapes and values.
void validateStoredPackage(const Package& p, PackageParts parts, const std::string& where) {
    Package head;
    head.info = p.info;
    head.relief = Image(2, 2, 4);
    head.ambient = Image(1, 1, 3);
    head.diffuse = head.specular = Image(1, 1, 4);
    validateSurfacePackage(head, where);
    validateStoredSurface(p, where);
    if (parts == PackageParts::Surface) return;
    const PackageLayout layout = packageLayout(p.info);
    const int views = p.info.directionSet().count();
    checkShape(shapeOf(p, "eigen", p.eigen), "eigen", {layout.eigen_size.x, layout.eigen_size.y, 4},
               where);
    checkShape(shapeOf(p, "weight", p.weight), "weight",
               {layout.weight_size.x, layout.weight_size.y, 4}, where);
    checkShape(shapeOf(p, "mean", p.mean), "mean", {views, views, 3}, where);
    checkFiniteValues(p.mean, "mean", where);
    checkShape(shapeOf(p, "projection", p.projection), "projection", {2, views, 3}, where);
    checkFiniteValues(p.projection, "projection", where);
    if (p.mean_fit.has_value() != (p.info.mean == MeanMode::Fit))
        throw Error(where + (p.mean_fit ? ": part 'mean_fit' is present but btf:mean is direct"
                                        : ": btf:mean is fit but part 'mean_fit' is missing"));
    if (!p.mean_fit) return;
    checkFiniteValues(meanFitImage(*p.mean_fit), "mean_fit", where);
    const float shininess = p.mean_fit->shininess;
    if (!(shininess >= kMinFitShininess && shininess <= kMaxFitShininess))
        throw Error(where + ": part 'mean_fit' has shininess " + std::to_string(shininess) +
                    ", outside [1, 10000]");
}

}  // namespace

Package readPackage(const std::filesystem::path& path, PackageParts parts, PackageForm form) {
    const std::string where = "package " + path.string();
    const auto in = openPackage(path, where);
    Package package;
    package.info = readHeader(in->spec(0, 0), where);
    Image fit_image;
    std::error_code ec;
    const double file_bytes = double(std::filesystem::file_size(path, ec));
    const std::vector<std::string> seen =
        readParts(*in, package, fit_image, parts, form, file_bytes, where);
    for (const PartEntry& part : kParts) {
        const bool present = std::find(seen.begin(), seen.end(), part.name) != seen.end();
        if (!present && part.image && storedInFile(package.info, part.name))
            throw Error(where + ": missing part '" + part.name + "'");
        if (!present || part.image || parts == PackageParts::Surface) continue;
        if (fit_image.width != 4 || fit_image.height != 1 || fit_image.channels != 3)
            throw Error(where + ": part 'mean_fit' is " + std::to_string(fit_image.width) + "x" +
                        std::to_string(fit_image.height) + " with " +
                        std::to_string(fit_image.channels) + " channels, expected 4x1 with 3");
        package.mean_fit = meanFitFromImage(fit_image);
    }
    const bool stored =
        form == PackageForm::Stored && package.info.storage == PackageStorage::Compact;
    if (parts == PackageParts::Surface) {
        stored ? validateStoredPackage(package, parts, where)
               : validateSurfacePackage(package, where);
        return package;
    }
    if (package.info.storage == PackageStorage::Compact && stored) {
        const DirectionSet set = headerDirections(package.info, where);
        package.stored["index"] = compactIndexCodes(set);
        package.stored["index_weight"] = compactIndexWeightCodes(set);
    } else if (package.info.storage == PackageStorage::Compact) {
        compactIndexMaps(headerDirections(package.info, where), package.index,
                         package.index_weight);
    }
    stored ? validateStoredPackage(package, parts, where) : validatePackage(package, where);
    return package;
}

}  // namespace btf
