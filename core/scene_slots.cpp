#include "core/scene_slots.h"

#include "core/error.h"
#include "core/generators.h"
#include "core/limits.h"

#include <algorithm>
#include <cmath>

namespace btf {

using nlohmann::json;
namespace fs = std::filesystem;

namespace {

constexpr double kHalfPi = 1.5707963267948966;
constexpr int kDefaultHeightSize = 512;

std::string sizeText(int w, int h) {
    return std::to_string(w) + "x" + std::to_string(h);
}

int slotChannels(Slot slot) {
    switch (slot) {
        case Slot::Height:
            return 1;
        case Slot::Ambient:
            return 3;
        default:
            return 4;
    }
}

// Converts any channel count to the slot's (see the table at the top).
Image toChannels(const Image& in, int want) {
    if (in.channels == want) return in;
    Image out(in.width, in.height, want);
    for (size_t t = 0; t < in.texelCount(); ++t) {
        const float* s = &in.data[t * size_t(in.channels)];
        float* d = &out.data[t * size_t(want)];
        const bool colour = in.channels >= 3;
        if (want == 1) {
            d[0] = colour ? 0.2126f * s[0] + 0.7152f * s[1] + 0.0722f * s[2] : s[0];
            continue;
        }
        for (int k = 0; k < 3; ++k) d[k] = colour ? s[k] : s[0];
        if (want == 4) d[3] = in.channels == 2 ? s[1] : in.channels >= 4 ? s[3] : 0.0f;
    }
    return out;
}

void checkTexels(const Image& image, Slot slot, const std::string& key, const std::string& source,
                 const SlotContext& ctx) {
    auto where = [&](size_t index) {
        const size_t texel = index / size_t(image.channels);
        return " at texel (" + std::to_string(texel % size_t(image.width)) + ", " +
               std::to_string(texel / size_t(image.width)) + ")";
    };
    const long bad = findNonFinite(image);
    if (bad >= 0) {
        throw Error(key + ": " + source + " has a non-finite value" + where(size_t(bad)) +
                    " channel " + std::to_string(bad % image.channels));
    }
    for (size_t i = 0; i < image.data.size(); ++i) {
        const float x = image.data[i];
        const int channel = int(i % size_t(image.channels));
        if (slot == Slot::Height) {
            if (x < 0.0f || x > 1.0f)
                throw Error(key + ": " + source + " has height " + json(x).dump() + where(i) +
                            ", outside [0, 1]");
        } else if (channel < 3) {
            if (x < 0.0f)
                throw Error(key + ": " + source + " has a negative value " + json(x).dump() +
                            where(i) + " channel " + std::to_string(channel));
        } else if (slot == Slot::Diffuse && ctx.diffuse_model == DiffuseModel::OrenNayar) {
            if (x < 0.0f || x > float(kHalfPi))
                throw Error(key + ": " + source + " has sigma " + json(x).dump() + where(i) +
                            " (alpha channel) outside [0, pi/2] radians for oren-nayar");
        } else if (slot == Slot::Specular && ctx.specular_model == SpecularModel::CookTorrance) {
            if (!(x > 0.0f))
                throw Error(key + ": " + source + " has roughness m = " + json(x).dump() +
                            where(i) + " (alpha channel); cook-torrance needs m > 0");
        } else if (slot == Slot::Specular && ctx.specular_model == SpecularModel::BlinnPhong) {
            if (x < 0.0f)
                throw Error(key + ": " + source + " has shininess s = " + json(x).dump() +
                            where(i) + " (alpha channel); blinn-phong needs s >= 0");
        }
    }
}

void readSize(const json& size, const std::string& key, int& w, int& h) {
    auto dim = [&](const json& v) {
        if (!isIntegral(v) || v.get<double>() < kTextureSize.min ||
            v.get<double>() > kTextureSize.max)
            throw Error(key + ": expected a size N or [W, H] with integers in " +
                        rangeText(kTextureSize) + ", got " + size.dump());
        return int(v.get<double>());
    };
    if (size.is_array() && size.size() == 2) {
        w = dim(size[0]);
        h = dim(size[1]);
    } else {
        w = h = dim(size);
    }
}

// A slot's image and how messages name where it came from.
struct SlotImage {
    Image image;
    std::string source;
};

SlotImage loadFileSlot(const json& slot, Slot kind, const std::string& key, const SlotContext& ctx,
                       json& out) {
    const int channels = slotChannels(kind);
    Image image;
    std::string source;
    Reader r(&slot, key, out, {"file"});
    const std::string name = r.text("file", "");
    fs::path path = name;
    if (path.is_relative()) path = ctx.base_dir / path;
    path = fs::absolute(path).lexically_normal();
    out["file"] = path.string();
    try {
        image = toChannels(readImage(path), channels);
    } catch (const Error& e) {
        throw Error(key + ".file: '" + name + "': " + e.what());
    }
    source = "texture '" + name + "'";
    return {std::move(image), source};
}

SlotImage loadValueSlot(const json& slot, Slot kind, const std::string& key, json& out) {
    const int channels = slotChannels(kind);
    Image image;
    std::string source;
    Reader r(&slot, key, out, {"value"});
    const json& value = slot.at("value");
    const bool count_ok = kind == Slot::Height ? value.size() == 1
                          : kind == Slot::Ambient
                              ? (value.size() == 1 || value.size() == 3)
                              : (value.size() == 1 || value.size() == 3 || value.size() == 4);
    const std::string counts = kind == Slot::Height    ? "1 number"
                               : kind == Slot::Ambient ? "1 or 3 numbers"
                                                       : "1, 3 or 4 numbers";
    bool numbers = value.is_array();
    for (const auto& x : value) numbers = numbers && x.is_number();
    if (!numbers || !count_ok)
        throw Error(key + ".value: expected an array of " + counts + ", got " + value.dump());
    Image constant(1, 1, int(value.size()));
    for (size_t k = 0; k < value.size(); ++k) constant.data[k] = value[k].get<float>();
    image = toChannels(constant, channels);
    out["value"] = value;
    source = "value " + value.dump();
    return {std::move(image), source};
}

SlotImage loadGeneratorSlot(const json& slot, Slot kind, const std::string& key,
                            const SlotContext& ctx, json& out) {
    const int channels = slotChannels(kind);
    Image image;
    std::string source;
    const json& name_json = slot.at("generator");
    if (!name_json.is_string())
        throw Error(key + ".generator: expected a generator name, got " + name_json.dump());
    const std::string name = name_json.get<std::string>();
    const GeneratorInfo* info = findGenerator(name);
    if (!info) {
        std::vector<std::string> names;
        for (const auto& g : generatorList()) names.push_back(g.name);
        throw Error(key + ".generator: unknown generator '" + name +
                    "' (known: " + joinNames(names) + ")");
    }
    if (info->needs_height && !ctx.height)
        throw Error(key + ".generator: '" + name + "' colours a height map; it cannot make one");
    int w = ctx.height ? ctx.height->width : kDefaultHeightSize;
    int h = ctx.height ? ctx.height->height : kDefaultHeightSize;
    if (slot.contains("size")) readSize(slot.at("size"), key + ".size", w, h);
    json params = slot;
    params.erase("generator");
    params.erase("size");
    params = completeGeneratorParams(*info, params, key);
    source = "generator '" + name + "'";
    out = params;
    out["generator"] = name;
    out["size"] = w == h ? json(w) : json::array({w, h});
    if (ctx.height && (w != ctx.height->width || h != ctx.height->height)) {
        throw Error(key + ": " + source + " is " + sizeText(w, h) + " but the height map is " +
                    sizeText(ctx.height->width, ctx.height->height));
    }
    image = toChannels(generateTexture(name, params, w, h, ctx.tiled, ctx.height), channels);
    return {std::move(image), source};
}

// Sides within core/limits.h (files included: the package reader refuses larger relief maps);
// other slots 1 x 1 or the height map's size.
void checkSlotSize(const SlotImage& s, Slot kind, const std::string& key, const SlotContext& ctx) {
    const Image& image = s.image;
    if (kind == Slot::Height && (image.width < kHeightSize.min || image.height < kHeightSize.min)) {
        throw Error(key + ": " + s.source + " is " + sizeText(image.width, image.height) +
                    "; a height map needs at least 2x2 samples (a flat one: {\"generator\": "
                    "\"plane\", \"level\": L})");
    }
    if (!kTextureSize.admits(image.width) || !kTextureSize.admits(image.height))
        throw Error(key + ": " + s.source + " is " + sizeText(image.width, image.height) +
                    "; sides must be in " + rangeText(kTextureSize));
    if (kind != Slot::Height && !(image.width == 1 && image.height == 1) &&
        (image.width != ctx.height->width || image.height != ctx.height->height)) {
        throw Error(key + ": " + s.source + " is " + sizeText(image.width, image.height) +
                    " but the height map is " + sizeText(ctx.height->width, ctx.height->height));
    }
}

// Loads one texture slot and records its effective form in `out`.
Image loadSlot(const json& slot, Slot kind, const std::string& key, const SlotContext& ctx,
               json& out) {
    const int sources = int(slot.is_object() && slot.contains("file")) +
                        int(slot.is_object() && slot.contains("value")) +
                        int(slot.is_object() && slot.contains("generator"));
    if (sources != 1) {
        throw Error(key +
                    ": a texture slot is {\"file\": PATH}, {\"value\": [...]} or "
                    "{\"generator\": NAME, ...}, got " +
                    slot.dump());
    }
    SlotImage s = slot.contains("file")    ? loadFileSlot(slot, kind, key, ctx, out)
                  : slot.contains("value") ? loadValueSlot(slot, kind, key, out)
                                           : loadGeneratorSlot(slot, kind, key, ctx, out);
    checkSlotSize(s, kind, key, ctx);
    checkTexels(s.image, kind, key, s.source, ctx);
    return std::move(s.image);
}

}  // namespace

Image readSlot(Reader& parent, const std::string& key, const json& fallback, Slot kind,
               const SlotContext& ctx) {
    const json* given = parent.find(key);
    return loadSlot(given ? *given : fallback, kind, parent.name(key), ctx, parent.out(key));
}

}  // namespace btf
