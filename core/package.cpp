#include "core/package.h"

#include "core/atomic_file.h"
#include "core/directions.h"
#include "core/error.h"
#include "core/ycbcr.h"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <memory>
#include <sstream>

namespace btf {
namespace {

constexpr int kViews = kDirectionCount;

// Part names in file order; mean_fit only with btf:mean = fit.
constexpr const char* kPartNames[] = {"eigen",   "weight",       "mean",       "mean_fit",
                                      "index",   "index_weight", "projection", "relief",
                                      "ambient", "diffuse",      "specular"};

std::string joinInts(const int* values, size_t count, char sep = ',') {
    std::string s;
    for (size_t i = 0; i < count; ++i) {
        if (i) s += sep;
        s += std::to_string(values[i]);
    }
    return s;
}

// Strict "a,b,c" of non-negative integers; throws with `what` on anything else.
std::vector<int> parseInts(const std::string& text, const std::string& what) {
    std::vector<int> out;
    size_t pos = 0;
    while (pos <= text.size()) {
        const size_t end = std::min(text.find(',', pos), text.size());
        int value = 0;
        const char* first = text.data() + pos;
        const char* last = text.data() + end;
        const auto result = std::from_chars(first, last, value);
        if (first == last || result.ec != std::errc() || result.ptr != last || value < 0)
            throw Error(what + " is \"" + text + "\", not a list of non-negative integers");
        out.push_back(value);
        pos = end + 1;
    }
    return out;
}

bool validBorder(const std::string& border) {
    if (border == "none" || border == "black" || border == "average") return true;
    const std::string prefix = "impute-";
    if (border.rfind(prefix, 0) != 0 || border.size() == prefix.size()) return false;
    for (size_t i = prefix.size(); i < border.size(); ++i)
        if (border[i] < '0' || border[i] > '9') return false;
    return std::stoi(border.substr(prefix.size())) >= 1;
}

void checkPart(const Image& image, const std::string& where, const std::string& name, int width,
               int height, int channels) {
    if (image.width != width || image.height != height || image.channels != channels)
        throw Error(where + ": part '" + name + "' is " + std::to_string(image.width) + "x" +
                    std::to_string(image.height) + " with " + std::to_string(image.channels) +
                    " channels, expected " + std::to_string(width) + "x" + std::to_string(height) +
                    " with " + std::to_string(channels));
    if (image.data.size() != size_t(width) * height * channels)
        throw Error(where + ": part '" + name + "' holds " + std::to_string(image.data.size()) +
                    " values, expected " + std::to_string(size_t(width) * height * channels));
    const long bad = findNonFinite(image);
    if (bad >= 0)
        throw Error(where + ": part '" + name + "' holds a non-finite value at texel " +
                    std::to_string(bad / channels));
}

// A texture part: 1 x 1 or the relief map's size.
void checkTexturePart(const Image& image, const Image& relief, const std::string& where,
                      const std::string& name, int channels) {
    if (image.width == 1 && image.height == 1)
        checkPart(image, where, name, 1, 1, channels);
    else
        checkPart(image, where, name, relief.width, relief.height, channels);
}

// The parts in file order; `fit_image` stands for mean_fit (built by the caller), which is
// listed only when the package has a fitted mean.
std::vector<std::pair<std::string, const Image*>> partsOf(const Package& p,
                                                          const Image* fit_image) {
    std::vector<std::pair<std::string, const Image*>> parts = {
        {"eigen", &p.eigen}, {"weight", &p.weight}, {"mean", &p.mean}};
    if (p.mean_fit) parts.push_back({"mean_fit", fit_image});
    for (const auto& part : std::initializer_list<std::pair<const char*, const Image*>>{
             {"index", &p.index},
             {"index_weight", &p.index_weight},
             {"projection", &p.projection},
             {"relief", &p.relief},
             {"ambient", &p.ambient},
             {"diffuse", &p.diffuse},
             {"specular", &p.specular}})
        parts.push_back({part.first, part.second});
    return parts;
}

MeanFit meanFitFromImage(const Image& image) {
    MeanFit fit;
    for (int c = 0; c < 3; ++c) {
        fit.ka[c] = image.at(0, 0, c);
        fit.kd[c] = image.at(1, 0, c);
        fit.ks[c] = image.at(2, 0, c);
    }
    fit.shininess = image.at(3, 0, 0);
    return fit;
}

}  // namespace

Image meanFitImage(const MeanFit& fit) {
    Image image(4, 1, 3);
    for (int c = 0; c < 3; ++c) {
        image.at(0, 0, c) = fit.ka[c];
        image.at(1, 0, c) = fit.kd[c];
        image.at(2, 0, c) = fit.ks[c];
    }
    image.at(3, 0, 0) = fit.shininess;
    return image;
}

std::vector<int> pyramidLevelSizes(int resolution) {
    std::vector<int> sizes;
    if (resolution < 1) return sizes;
    int s = resolution;
    sizes.push_back(s);
    while (s > 4) {
        s = (s + 1) / 2;
        sizes.push_back(s);
    }
    return sizes;
}

glm::vec3 evalMeanFit(const MeanFit& fit, const glm::vec3& light, const glm::vec3& view) {
    const float n_dot_l = std::clamp(light.z, 0.0f, 1.0f);
    const glm::vec3 sum = light + view;
    const float len = glm::length(sum);
    // l = -v has no half vector; n is the limit of h for v and l both near the normal and a
    // finite choice otherwise (the 81 directions never meet this case).
    const glm::vec3 h = len > 1e-6f ? sum / len : glm::vec3(0, 0, 1);
    const float n_dot_h = std::clamp(h.z, 0.0f, 1.0f);
    return fit.ka + fit.kd * n_dot_l + fit.ks * std::pow(n_dot_h, fit.shininess);
}

glm::ivec2 PackageLayout::weightTileOrigin(int level, int group) const {
    if (level == 0) return {group * level_sizes[0], 0};
    int x = 0;
    for (int k = 1; k < level; ++k) x += groups * level_sizes[k];
    return {x + group * level_sizes[level], level_sizes[0]};
}

PackageLayout packageLayout(const std::vector<int>& level_sizes,
                            const std::array<int, 3>& components) {
    PackageLayout layout;
    layout.level_sizes = level_sizes;
    layout.components = components;
    int first = 0;
    for (int c = 0; c < 3; ++c) {
        layout.group_count[c] =
            (std::max(components[c], 0) + kComponentsPerTexel - 1) / kComponentsPerTexel;
        layout.first_group[c] = first;
        first += layout.group_count[c];
    }
    layout.groups = first;
    const int levels = int(level_sizes.size());
    if (layout.groups == 0 || levels == 0) return layout;  // 1 x 1 placeholders
    layout.eigen_size = {81 * levels, 81 * layout.groups};
    int rest = 0;
    for (int k = 1; k < levels; ++k) rest += level_sizes[k];
    layout.weight_size = {layout.groups * std::max(level_sizes[0], rest),
                          level_sizes[0] + (levels > 1 ? level_sizes[1] : 0)};
    return layout;
}

float eigenValue(const Package& package, const PackageLayout& layout, int level, int channel,
                 int component, int view, int light) {
    const glm::ivec2 t = layout.eigenTexel(level, layout.group(channel, component), view, light);
    return package.eigen.at(t.x, t.y, component % kComponentsPerTexel);
}

float weightValue(const Package& package, const PackageLayout& layout, int level, int channel,
                  int component, int x, int y) {
    const glm::ivec2 o = layout.weightTileOrigin(level, layout.group(channel, component));
    return package.weight.at(o.x + x, o.y + y, component % kComponentsPerTexel);
}

glm::vec3 meanValue(const Package& package, int view, int light) {
    const float* t = package.mean.texel(light, view);
    return {t[0], t[1], t[2]};
}

Image reconstructImage(const Package& package, int view, int light, int finest_level,
                       bool fitted_mean) {
    const PackageInfo& info = package.info;
    const PackageLayout layout = packageLayout(info.level_sizes, info.components);
    const int r = info.resolution;
    const int levels = info.levels();
    if (view < 0 || view >= kViews || light < 0 || light >= kViews)
        throw Error("reconstructImage: view/light index out of range");
    if (fitted_mean && !package.mean_fit)
        throw Error("reconstructImage: the package has no fitted mean (btf:mean is direct)");
    glm::vec3 mu = meanValue(package, view, light);
    if (fitted_mean)
        mu = evalMeanFit(*package.mean_fit, direction(light).vector(), direction(view).vector());
    Image out(r, r, 3);
    for (int y = 0; y < r; ++y) {
        for (int x = 0; x < r; ++x) {
            glm::vec3 ycc = mu;
            for (int k = std::max(finest_level, 0); k < levels; ++k) {
                for (int c = 0; c < 3; ++c) {
                    for (int j = 0; j < info.level_components[k][c]; ++j)
                        ycc[c] += weightValue(package, layout, k, c, j, x >> k, y >> k) *
                                  eigenValue(package, layout, k, c, j, view, light);
                }
            }
            const glm::vec3 rgb = ycbcrToRgb(ycc);
            for (int c = 0; c < 3; ++c) out.at(x, y, c) = rgb[c];
        }
    }
    return out;
}

std::vector<std::pair<std::string, size_t>> packagePartBytes(const Package& package) {
    std::vector<std::pair<std::string, size_t>> bytes;
    Image fit;
    if (package.mean_fit) fit = meanFitImage(*package.mean_fit);
    for (const auto& [name, image] : partsOf(package, &fit))
        bytes.push_back({name, image->data.size() * sizeof(float)});
    return bytes;
}

void validatePackage(const Package& p, const std::string& where) {
    const PackageInfo& info = p.info;
    if (info.format_version != kPackageFormatVersion)
        throw Error(where + ": btf:format_version is " + std::to_string(info.format_version) +
                    ", this build reads " + std::to_string(kPackageFormatVersion));
    if (info.direction_set != kPackageDirectionSet)
        throw Error(where + ": btf:directions is \"" + info.direction_set + "\", expected \"" +
                    kPackageDirectionSet + "\"");
    if (info.color_space != kPackageColorSpace)
        throw Error(where + ": btf:color is \"" + info.color_space + "\", expected \"" +
                    kPackageColorSpace + "\"");
    if (info.resolution < 1 || info.resolution > 8192)
        throw Error(where + ": btf:resolution " + std::to_string(info.resolution) +
                    " is outside [1, 8192]");
    if (info.level_sizes != pyramidLevelSizes(info.resolution))
        throw Error(where + ": btf:level_sizes \"" +
                    joinInts(info.level_sizes.data(), info.level_sizes.size()) +
                    "\" disagrees with btf:resolution " + std::to_string(info.resolution) +
                    " (expected \"" +
                    joinInts(pyramidLevelSizes(info.resolution).data(),
                             pyramidLevelSizes(info.resolution).size()) +
                    "\")");
    const int levels = info.levels();
    for (int c = 0; c < 3; ++c) {
        if (info.components[c] < 0 || info.components[c] > kViews * kViews)
            throw Error(where + ": btf:components has " + std::to_string(info.components[c]) +
                        " for " + kChannelNames[c] + ", outside [0, 6561]");
        if (info.requested_components[c] < info.components[c])
            throw Error(where + ": btf:components exceeds btf:requested_components for " +
                        kChannelNames[c]);
    }
    if (int(info.level_components.size()) != levels)
        throw Error(where + ": btf:level_components has " +
                    std::to_string(info.level_components.size()) + " levels, btf:levels is " +
                    std::to_string(levels));
    std::array<int, 3> most{0, 0, 0};
    for (int k = 0; k < levels; ++k)
        for (int c = 0; c < 3; ++c) {
            const int kept = info.level_components[k][c];
            if (kept < 0 || kept > info.components[c])
                throw Error(where + ": btf:level_components gives level " + std::to_string(k) +
                            " " + kChannelNames[c] + " " + std::to_string(kept) +
                            " components, outside [0, " + std::to_string(info.components[c]) + "]");
            most[c] = std::max(most[c], kept);
        }
    if (most != info.components)
        throw Error(where + ": btf:components \"" + joinInts(info.components.data(), 3) +
                    "\" is not the most btf:level_components keeps (\"" + joinInts(most.data(), 3) +
                    "\")");
    if (!validBorder(info.border))
        throw Error(where + ": btf:border is \"" + info.border +
                    "\", expected none, black, average or impute-N");
    if (info.mean != "direct" && info.mean != "fit")
        throw Error(where + ": btf:mean is \"" + info.mean + "\", expected direct or fit");
    if (info.diffuse_model != "none" && info.diffuse_model != "lambert" &&
        info.diffuse_model != "oren-nayar")
        throw Error(where + ": btf:diffuse_model is \"" + info.diffuse_model + "\"");
    if (info.specular_model != "none" && info.specular_model != "blinn-phong" &&
        info.specular_model != "cook-torrance")
        throw Error(where + ": btf:specular_model is \"" + info.specular_model + "\"");
    if (!std::isfinite(info.depth) || info.depth < 0.0f)
        throw Error(where + ": btf:depth is not a finite non-negative number");
    if (!std::isfinite(info.light_intensity))
        throw Error(where + ": btf:light_intensity is not finite");

    const PackageLayout layout = packageLayout(info.level_sizes, info.components);
    checkPart(p.eigen, where, "eigen", layout.eigen_size.x, layout.eigen_size.y, 4);
    checkPart(p.weight, where, "weight", layout.weight_size.x, layout.weight_size.y, 4);
    checkPart(p.mean, where, "mean", kViews, kViews, 3);
    if (p.mean_fit.has_value() != (info.mean == "fit"))
        throw Error(where + (p.mean_fit ? ": part 'mean_fit' is present but btf:mean is direct"
                                        : ": btf:mean is fit but part 'mean_fit' is missing"));
    if (p.mean_fit) {
        checkPart(meanFitImage(*p.mean_fit), where, "mean_fit", 4, 1, 3);
        const float s = p.mean_fit->shininess;
        if (!(s >= kMinFitShininess && s <= kMaxFitShininess))
            throw Error(where + ": part 'mean_fit' has shininess " + std::to_string(s) +
                        ", outside [1, 10000]");
    }
    checkPart(p.index, where, "index", kIndexMapWidth, kIndexMapHeight, 3);
    checkPart(p.index_weight, where, "index_weight", kIndexMapWidth, kIndexMapHeight, 3);
    for (size_t i = 0; i < p.index.data.size(); ++i) {
        const float id = p.index.data[i];
        if (id < 0.0f || id > float(kViews - 1) || id != std::floor(id))
            throw Error(where + ": part 'index' texel " + std::to_string(i / 3) + " holds " +
                        std::to_string(id) + ", not a direction index");
        const float w = p.index_weight.data[i];
        // Weights come from barycentric coordinates: a little rounding outside [0, 1] is
        // fine, anything else is a broken map.
        if (w < -1e-4f || w > 1.0f + 1e-4f)
            throw Error(where + ": part 'index_weight' texel " + std::to_string(i / 3) +
                        " holds weight " + std::to_string(w) + ", outside [0, 1]");
    }
    checkPart(p.projection, where, "projection", 2, kViews, 3);
    if (p.relief.width < 1 || p.relief.height < 1 || p.relief.channels != 4)
        throw Error(where + ": part 'relief' is " + std::to_string(p.relief.width) + "x" +
                    std::to_string(p.relief.height) + " with " + std::to_string(p.relief.channels) +
                    " channels, expected 4 channels");
    checkPart(p.relief, where, "relief", p.relief.width, p.relief.height, 4);
    checkTexturePart(p.ambient, p.relief, where, "ambient", 3);
    checkTexturePart(p.diffuse, p.relief, where, "diffuse", 4);
    checkTexturePart(p.specular, p.relief, where, "specular", 4);
}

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
