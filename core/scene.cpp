// Scene file loading and validation (DESIGN.md, "Scene file", version 1), --set overrides
// and bilinear texture sampling on the height-sample grid.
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
//   shadows                  true
//   interreflection.bounces  0            (0..16)
//   interreflection.samples  16           (1..65536)
//   tiled                    false
//   base.shape               "plane"      (plane | torus | sphere)
//   base.params              torus: {"major_radius": 1.0, "minor_radius": 0.4 (< major),
//                                    "repeat": [8, 3]}; sphere: {"radius": 1.0,
//                                    "repeat": [8, 4]}; plane: {} (core/base_surface.h;
//                                    torus and sphere need "tiled": true)
//   btf.resolution           64           (power of two, 8..4096)
//   btf.spp                  4            (1..65536)
//   btf.components           [16, 4, 4]   ([Y, Cb, Cr] integers >= 0, or "Y/Cb/Cr")
//   btf.border               "average"    (none | black | average | impute-N, N in 1..100)
//   btf.mean                 "direct"     (direct | fit)
//   btf.seed                 0            (integer >= 0)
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
#include "core/generators.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>

namespace btf {

using nlohmann::json;
namespace fs = std::filesystem;

void Texture::sample(float u, float v, bool tiled, float* out) const {
    const int w = image.width, h = image.height, c = image.channels;
    if (image.empty()) return;  // precondition violated: nothing to sample, out untouched
    // NaN coordinates would turn into out-of-range indices below; clamp them to the corner.
    if (!std::isfinite(u)) u = 0.0f;
    if (!std::isfinite(v)) v = 0.0f;
    int x0, x1, y0, y1;
    float fx, fy;
    if (tiled) {
        // Texel i sits at u = i / W: x = u W, wrapped into [0, W).
        const float x = (u - std::floor(u)) * float(w);
        const float y = ((1.0f - v) - std::floor(1.0f - v)) * float(h);
        x0 = std::min(int(x), w - 1);
        y0 = std::min(int(y), h - 1);
        fx = x - float(x0);
        fy = y - float(y0);
        x1 = (x0 + 1) % w;
        y1 = (y0 + 1) % h;
    } else {
        // Texel i sits at u = i / (W - 1); clamp to the border texels.
        const float x = std::clamp(u, 0.0f, 1.0f) * float(std::max(w - 1, 0));
        const float y = (1.0f - std::clamp(v, 0.0f, 1.0f)) * float(std::max(h - 1, 0));
        x0 = std::min(int(x), std::max(w - 2, 0));
        y0 = std::min(int(y), std::max(h - 2, 0));
        fx = std::min(x - float(x0), 1.0f);
        fy = std::min(y - float(y0), 1.0f);
        x1 = std::min(x0 + 1, w - 1);
        y1 = std::min(y0 + 1, h - 1);
    }
    const float* t00 = image.texel(x0, y0);
    const float* t10 = image.texel(x1, y0);
    const float* t01 = image.texel(x0, y1);
    const float* t11 = image.texel(x1, y1);
    for (int k = 0; k < c; ++k) {
        const float top = t00[k] + fx * (t10[k] - t00[k]);
        const float bottom = t01[k] + fx * (t11[k] - t01[k]);
        out[k] = top + fy * (bottom - top);
    }
}

namespace {

constexpr double kHalfPi = 1.5707963267948966;
constexpr int kDefaultHeightSize = 512;
constexpr int kMaxTextureSize = 8192;

std::string joinKey(const std::string& path, const std::string& key) {
    return path.empty() ? key : path + "." + key;
}

std::string joinNames(const std::vector<std::string>& names) {
    std::string out;
    for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
    return out;
}

std::string formatNumber(double x) {
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%.10g", x);
    return buffer;
}

bool allDigits(const std::string& s) {
    return !s.empty() &&
           std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

std::string sizeText(int w, int h) {
    return std::to_string(w) + "x" + std::to_string(h);
}

bool isIntegral(const json& v) {
    return v.is_number_integer() ||
           (v.is_number_float() && std::floor(v.get<double>()) == v.get<double>() &&
            std::abs(v.get<double>()) < 9007199254740992.0);
}

// Reads one JSON object: refuses keys it does not know up front, then hands out typed
// values (or their defaults) and records each in `out`, the effective scene.
class Reader {
public:
    Reader(const json* object, std::string path, json& out, std::vector<std::string> known)
        : path_(std::move(path)), out_(out) {
        static const json empty = json::object();
        object_ = object ? object : &empty;
        if (!object_->is_object())
            throw Error(path_ + ": expected an object, got " + object_->dump());
        out_ = json::object();
        for (const auto& item : object_->items()) {
            if (std::find(known.begin(), known.end(), item.key()) == known.end()) {
                throw Error("unknown key '" + joinKey(path_, item.key()) +
                            "' (known: " + joinNames(known) + ")");
            }
        }
    }

    const json* find(const std::string& key) const {
        const auto it = object_->find(key);
        return it == object_->end() ? nullptr : &*it;
    }
    std::string name(const std::string& key) const { return joinKey(path_, key); }
    json& out(const std::string& key) { return out_[key]; }

    bool boolean(const std::string& key, bool fallback) {
        const json* v = find(key);
        if (v && !v->is_boolean())
            throw Error(name(key) + ": expected true or false, got " + v->dump());
        return out_[key] = v ? v->get<bool>() : fallback;
    }

    double number(const std::string& key, double fallback, double lo, double hi) {
        const json* v = find(key);
        if (v && !v->is_number()) throw Error(name(key) + ": expected a number, got " + v->dump());
        const double x = v ? v->get<double>() : fallback;
        checkRange(key, x, lo, hi, v);
        return out_[key] = x;
    }

    int64_t integer(const std::string& key, int64_t fallback, int64_t lo, int64_t hi) {
        const json* v = find(key);
        if (v && !isIntegral(*v))
            throw Error(name(key) + ": expected an integer, got " + v->dump());
        const double x = v ? v->get<double>() : double(fallback);
        checkRange(key, x, double(lo), double(hi), v);  // before the cast, which could overflow
        return out_[key] = int64_t(x);
    }

    std::string text(const std::string& key, const std::string& fallback) {
        const json* v = find(key);
        if (v && !v->is_string()) throw Error(name(key) + ": expected a string, got " + v->dump());
        return out_[key] = v ? v->get<std::string>() : fallback;
    }

    // Index of the value in `choices`.
    int choice(const std::string& key, const std::string& fallback,
               const std::vector<std::string>& choices) {
        const std::string s = text(key, fallback);
        const auto it = std::find(choices.begin(), choices.end(), s);
        if (it == choices.end())
            throw Error(name(key) + ": '" + s + "' is not one of " + joinNames(choices));
        return int(it - choices.begin());
    }

private:
    void checkRange(const std::string& key, double x, double lo, double hi, const json* v) const {
        if (x >= lo && x <= hi) return;
        const std::string shown = v ? v->dump() : formatNumber(x);
        if (hi >= 1e300) throw Error(name(key) + ": " + shown + " must be >= " + formatNumber(lo));
        throw Error(name(key) + ": " + shown + " must be in [" + formatNumber(lo) + ", " +
                    formatNumber(hi) + "]");
    }

    const json* object_;
    std::string path_;
    json& out_;
};

// What a texture slot holds and how its texels are checked.
enum class Slot { Height, Ambient, Diffuse, Specular };

struct SlotContext {
    fs::path base_dir;
    bool tiled = false;
    const Image* height = nullptr;  // null while loading the height map itself
    DiffuseModel diffuse_model = DiffuseModel::Lambert;
    SpecularModel specular_model = SpecularModel::None;
};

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
        if (!isIntegral(v) || v.get<double>() < 1 || v.get<double>() > kMaxTextureSize)
            throw Error(key + ": expected a size N or [W, H] with integers in [1, " +
                        std::to_string(kMaxTextureSize) + "], got " + size.dump());
        return int(v.get<double>());
    };
    if (size.is_array() && size.size() == 2) {
        w = dim(size[0]);
        h = dim(size[1]);
    } else {
        w = h = dim(size);
    }
}

// Loads one texture slot and records its effective form in `out`.
Image loadSlot(const json& slot, Slot kind, const std::string& key, const SlotContext& ctx,
               json& out) {
    const int channels = slotChannels(kind);
    const int sources = int(slot.is_object() && slot.contains("file")) +
                        int(slot.is_object() && slot.contains("value")) +
                        int(slot.is_object() && slot.contains("generator"));
    if (sources != 1) {
        throw Error(key +
                    ": a texture slot is {\"file\": PATH}, {\"value\": [...]} or "
                    "{\"generator\": NAME, ...}, got " +
                    slot.dump());
    }
    Image image;
    std::string source;
    if (slot.contains("file")) {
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
    } else if (slot.contains("value")) {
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
    } else {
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
            throw Error(key + ".generator: '" + name +
                        "' colours a height map; it cannot make one");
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
    }
    if (kind == Slot::Height && (image.width < 2 || image.height < 2)) {
        throw Error(key + ": " + source + " is " + sizeText(image.width, image.height) +
                    "; a height map needs at least 2x2 samples (a flat one: {\"generator\": "
                    "\"plane\", \"level\": L})");
    }
    if (kind != Slot::Height && !(image.width == 1 && image.height == 1) &&
        (image.width != ctx.height->width || image.height != ctx.height->height)) {
        throw Error(key + ": " + source + " is " + sizeText(image.width, image.height) +
                    " but the height map is " + sizeText(ctx.height->width, ctx.height->height));
    }
    checkTexels(image, kind, key, source, ctx);
    return image;
}

Image readSlot(Reader& parent, const std::string& key, const json& fallback, Slot kind,
               const SlotContext& ctx) {
    const json* given = parent.find(key);
    return loadSlot(given ? *given : fallback, kind, parent.name(key), ctx, parent.out(key));
}

void readBtf(Reader& top, BtfSettings& btf) {
    Reader r(top.find("btf"), "btf", top.out("btf"),
             {"resolution", "spp", "components", "border", "mean", "seed"});
    btf.resolution = int(r.integer("resolution", 64, 8, 4096));
    if ((btf.resolution & (btf.resolution - 1)) != 0)
        throw Error("btf.resolution: " + std::to_string(btf.resolution) + " is not a power of two");
    btf.spp = int(r.integer("spp", 4, 1, 65536));

    // components: [Y, Cb, Cr] or the thesis's preset notation "Y/Cb/Cr".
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
    for (size_t k = 0; k < 3; ++k) btf.components[k] = int(components[k].get<double>());
    r.out("components") = json::array({btf.components[0], btf.components[1], btf.components[2]});

    const std::string border = r.text("border", "average");
    btf.impute_passes = 0;
    if (border == "none") {
        btf.border = BorderMode::None;
    } else if (border == "black") {
        btf.border = BorderMode::Black;
    } else if (border == "average") {
        btf.border = BorderMode::Average;
    } else {
        const std::string prefix = "impute-";
        const std::string n = border.substr(std::min(border.size(), prefix.size()));
        const bool digits =
            border.compare(0, prefix.size(), prefix) == 0 && allDigits(n) && n.size() <= 3;
        if (!digits || std::stoi(n) < 1 || std::stoi(n) > 100) {
            throw Error("btf.border: '" + border +
                        "' is not one of none, black, average, impute-N (N in 1..100)");
        }
        btf.border = BorderMode::Impute;
        btf.impute_passes = std::stoi(n);
        r.out("border") = "impute-" + std::to_string(btf.impute_passes);
    }
    btf.mean = MeanMode(r.choice("mean", "direct", {"direct", "fit"}));

    const json* seed = r.find("seed");
    if (seed && !(seed->is_number_unsigned() || (isIntegral(*seed) && seed->get<double>() >= 0)))
        throw Error("btf.seed: expected an integer >= 0, got " + seed->dump());
    btf.seed = !seed                        ? 0
               : seed->is_number_unsigned() ? seed->get<uint64_t>()
                                            : uint64_t(seed->get<double>());
    r.out("seed") = btf.seed;
}

Scene buildScene(json doc, const fs::path& base_dir, const std::vector<std::string>& overrides,
                 const std::string& default_name) {
    for (const auto& o : overrides) applyOverride(doc, o);
    if (!doc.is_object()) throw Error("the scene must be a JSON object, got " + doc.dump());
    Scene scene;
    json& eff = scene.json;
    Reader top(&doc, "", eff,
               {"version", "name", "height", "depth", "ambient", "diffuse", "specular", "light",
                "shadows", "interreflection", "tiled", "base", "btf"});
    const json* version = top.find("version");
    if (!version) throw Error("version: missing (this reader knows version 1)");
    if (!isIntegral(*version) || version->get<double>() != 1)
        throw Error("version: " + version->dump() + " is not supported (only version 1)");
    eff["version"] = 1;

    scene.name = top.text("name", default_name);
    scene.depth = float(top.number("depth", 0.1, 0.0, 1e300));
    scene.shadows = top.boolean("shadows", true);
    scene.tiled = top.boolean("tiled", false);
    {
        Reader light(top.find("light"), "light", top.out("light"), {"intensity"});
        scene.light_intensity = float(light.number("intensity", 1.0, 0.0, 1e300));
    }
    {
        Reader ir(top.find("interreflection"), "interreflection", top.out("interreflection"),
                  {"bounces", "samples"});
        scene.bounces = int(ir.integer("bounces", 0, 0, 16));
        scene.bounce_samples = int(ir.integer("samples", 16, 1, 65536));
    }
    {
        Reader base(top.find("base"), "base", top.out("base"), {"shape", "params"});
        scene.base = BaseShape(base.choice("shape", "plane", {"plane", "torus", "sphere"}));
        const json* params = base.find("params");
        if (params && !params->is_object())
            throw Error("base.params: expected an object, got " + params->dump());
        // Validated here (core/base_surface.h: names the bad key; curved bases need a tiled
        // scene) and stored with the shape's defaults filled in.
        scene.base_params =
            BaseSurface::make(scene.base, params ? *params : json::object(), scene.tiled).params();
        base.out("params") = scene.base_params;
    }
    readBtf(top, scene.btf);

    Reader diffuse(top.find("diffuse"), "diffuse", top.out("diffuse"), {"model", "map"});
    Reader specular(top.find("specular"), "specular", top.out("specular"), {"model", "map"});
    // Enum order matches DiffuseModel / SpecularModel.
    scene.diffuse_model =
        DiffuseModel(diffuse.choice("model", "lambert", {"none", "lambert", "oren-nayar"}));
    scene.specular_model =
        SpecularModel(specular.choice("model", "none", {"none", "blinn-phong", "cook-torrance"}));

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

void applyOverride(json& doc, const std::string& assignment) {
    const std::string where = "override '" + assignment + "'";
    const size_t eq = assignment.find('=');
    if (eq == std::string::npos || eq == 0) throw Error(where + ": expected KEY=VALUE");
    const std::string key = assignment.substr(0, eq), text = assignment.substr(eq + 1);
    std::vector<std::string> parts;
    for (size_t start = 0;;) {
        const size_t dot = key.find('.', start);
        parts.push_back(
            key.substr(start, dot == std::string::npos ? std::string::npos : dot - start));
        if (parts.back().empty()) throw Error(where + ": empty part in key '" + key + "'");
        if (dot == std::string::npos) break;
        start = dot + 1;
    }
    // VALUE is JSON when it parses as JSON (16, true, [8,2,2], {"value": [1]}), else a string.
    json value = json::parse(text, nullptr, false);
    if (value.is_discarded()) value = text;

    json* node = &doc;
    std::string path;
    for (size_t k = 0; k < parts.size(); ++k) {
        const std::string& part = parts[k];
        if (node->is_null()) *node = json::object();
        if (node->is_array()) {
            const bool index = allDigits(part) && part.size() < 9;
            if (!index || std::stoul(part) >= node->size())
                throw Error(where + ": '" + path + "' has no element " + part);
            node = &(*node)[std::stoul(part)];
        } else if (node->is_object()) {
            node = &(*node)[part];
        } else {
            throw Error(where + ": '" + path + "' is " + node->dump() + ", not an object");
        }
        path = joinKey(path, part);
    }
    *node = value;
}

Scene sceneFromJson(json json_doc, const fs::path& base_dir,
                    const std::vector<std::string>& overrides) {
    return buildLabelled(std::move(json_doc), base_dir, overrides, "scene", "scene");
}

Scene loadScene(const fs::path& file, const std::vector<std::string>& overrides) {
    const std::string label = "scene " + file.string();
    std::error_code ec;
    if (!fs::is_regular_file(file, ec)) throw Error(label + ": file not found");
    std::ifstream stream(file);
    if (!stream) throw Error(label + ": cannot open the file");
    json doc = json::parse(stream, nullptr, false);
    if (doc.is_discarded()) {
        // Parse again with exceptions for the position of the error.
        std::ifstream again(file);
        try {
            doc = json::parse(again);
        } catch (const json::parse_error& e) {
            throw Error(label + ": invalid JSON: " + e.what());
        }
    }
    Scene scene =
        buildLabelled(std::move(doc), file.parent_path(), overrides, file.stem().string(), label);
    scene.file = file;
    return scene;
}

}  // namespace btf
