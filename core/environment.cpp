#include "core/environment.h"

#include "core/error.h"
#include "core/json_reader.h"
#include "core/math.h"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace btf {

using nlohmann::json;
namespace fs = std::filesystem;

// ---------------------------------------------------------------------------------------
// Preetham et al. 1999: Perez et al. 1993's all-weather model F(theta, gamma) =
// (1 + A e^(B / cos theta)) (1 + C e^(D gamma) + E cos^2 gamma) for Y, x and y, with the
// coefficients' linear fits in turbidity T (appendix A.2), the zenith luminance (eq. in A.2,
// chi = (4/9 - T/120)(pi - 2 theta_s)) and the zenith chromaticities' polynomial fits.

namespace {

struct Perez {
    double a, b, c, d, e;
    double operator()(double cos_theta, double gamma) const {
        const double cos_gamma = std::cos(gamma);
        // cos theta > 0 above the horizon; the floor keeps e^(B / cos) finite at it (B < 0)
        return (1.0 + a * std::exp(b / std::max(cos_theta, 1e-4))) *
               (1.0 + c * std::exp(d * gamma) + e * cos_gamma * cos_gamma);
    }
};

Perez perezY(double t) {
    return {0.1787 * t - 1.4630, -0.3554 * t + 0.4275, -0.0227 * t + 5.3251, 0.1206 * t - 2.5771,
            -0.0670 * t + 0.3703};
}
Perez perezX(double t) {
    return {-0.0193 * t - 0.2592, -0.0665 * t + 0.0008, -0.0004 * t + 0.2125, -0.0641 * t - 0.8989,
            -0.0033 * t + 0.0452};
}
Perez perezLittleY(double t) {
    return {-0.0167 * t - 0.2608, -0.0950 * t + 0.0092, -0.0079 * t + 0.2102, -0.0441 * t - 1.6537,
            -0.0109 * t + 0.0529};
}

// [T^2 T 1] M [theta_s^3 theta_s^2 theta_s 1]^T
double zenithChromaticity(const double m[3][4], double t, double ts) {
    const double tv[3] = {t * t, t, 1.0};
    const double sv[4] = {ts * ts * ts, ts * ts, ts, 1.0};
    double sum = 0.0;
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 4; ++c) sum += tv[r] * m[r][c] * sv[c];
    return sum;
}

constexpr double kZenithX[3][4] = {{0.00166, -0.00375, 0.00209, 0.0},
                                   {-0.02903, 0.06377, -0.03202, 0.00394},
                                   {0.11693, -0.21196, 0.06052, 0.25886}};
constexpr double kZenithY[3][4] = {{0.00275, -0.00610, 0.00317, 0.0},
                                   {-0.04214, 0.08970, -0.04153, 0.00516},
                                   {0.15346, -0.26756, 0.06670, 0.26688}};

// CIE xyY -> linear sRGB (Rec. 709 primaries, D65 white).
glm::vec3 xyYToRgb(double x, double y, double luminance) {
    if (y <= 0.0 || luminance <= 0.0) return glm::vec3(0.0f);
    const double big_x = x * luminance / y;
    const double big_z = (1.0 - x - y) * luminance / y;
    const glm::dvec3 rgb(3.2404542 * big_x - 1.5371385 * luminance - 0.4985314 * big_z,
                         -0.9692660 * big_x + 1.8760108 * luminance + 0.0415560 * big_z,
                         0.0556434 * big_x - 0.2040259 * luminance + 1.0572252 * big_z);
    return glm::vec3(glm::max(rgb, glm::dvec3(0.0)));
}

float luminance(const glm::vec3& rgb) {
    return 0.2126f * rgb.x + 0.7152f * rgb.y + 0.0722f * rgb.z;
}

// Integral of cos(theta) sin(theta) over the theta band of row j of an H-row map.
double rowCosineIntegral(int j, int h) {
    const double s0 = std::sin(kPi * double(j) / h), s1 = std::sin(kPi * double(j + 1) / h);
    return 0.5 * (s1 * s1 - s0 * s0);
}

double rowSolidAngleBand(int j, int h) {
    return std::cos(kPi * double(j) / h) - std::cos(kPi * double(j + 1) / h);
}

float wrapAngle(float phi) {
    const float two_pi = 2.0f * kPi;
    phi = std::fmod(phi, two_pi);
    return phi < 0.0f ? phi + two_pi : phi;
}

}  // namespace

glm::vec3 preethamSky(const SkyParameters& sky, const glm::vec3& w) {
    const double t = sky.turbidity, ts = sky.sun_theta;
    const glm::vec3 sun(std::sin(sky.sun_theta) * std::cos(sky.sun_phi),
                        std::sin(sky.sun_theta) * std::sin(sky.sun_phi), std::cos(sky.sun_theta));
    const double gamma = std::acos(std::clamp(double(glm::dot(w, sun)), -1.0, 1.0));
    const double cos_theta = w.z;
    const double chi = (4.0 / 9.0 - t / 120.0) * (kPi - 2.0 * ts);
    const double zenith_y =
        std::max((4.0453 * t - 4.9710) * std::tan(chi) - 0.2155 * t + 2.4192, 0.0);
    const double zenith_x = zenithChromaticity(kZenithX, t, ts);
    const double zenith_little_y = zenithChromaticity(kZenithY, t, ts);
    // Each quantity relative to its zenith value: F(theta, gamma) / F(0, theta_s).
    auto relative = [&](const Perez& f) { return f(cos_theta, gamma) / f(1.0, ts); };
    return xyYToRgb(zenith_x * relative(perezX(t)), zenith_little_y * relative(perezLittleY(t)),
                    zenith_y * relative(perezY(t)));
}

Image skyMap(const SkyParameters& sky) {
    const int w = sky.width, h = sky.height;
    Image map(w, h, 3, 0.0f);
    double irradiance = 0.0;
    for (int j = 0; j < h / 2; ++j) {
        const float theta = kPi * (float(j) + 0.5f) / float(h);
        for (int i = 0; i < w; ++i) {
            const float phi = 2.0f * kPi * (float(i) + 0.5f) / float(w);
            const glm::vec3 dir(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi),
                                std::cos(theta));
            const glm::vec3 rgb = preethamSky(sky, dir);
            std::copy(&rgb.x, &rgb.x + 3, map.texel(i, j));
            irradiance += luminance(rgb) * rowCosineIntegral(j, h) * (2.0 * kPi / w);
        }
    }
    if (!(irradiance > 0.0))
        throw Error("light.environment: the sky has no light above the horizon");
    const float scale = float(sky.irradiance / irradiance);
    for (float& x : map.data) x *= scale;
    return map;
}

// ---------------------------------------------------------------------------------------

Environment::Environment(Image map, float rotation, std::string description)
    : map_(std::move(map)), rotation_(rotation), description_(std::move(description)) {
    assert(map_.channels == 3 && map_.width >= 1 && map_.height >= 2 && map_.height % 2 == 0);
    rows_ = map_.height / 2;
    const float* first = map_.texel(0, 0);
    uniform_value_ = glm::vec3(first[0], first[1], first[2]);
    uniform_ = true;
    for (int j = 0; j < rows_ && uniform_; ++j)
        for (int i = 0; i < map_.width; ++i) {
            const float* t = map_.texel(i, j);
            if (t[0] != first[0] || t[1] != first[1] || t[2] != first[2]) {
                uniform_ = false;
                break;
            }
        }
    buildDistribution();
}

Environment Environment::fromValue(const glm::vec3& value, float rotation) {
    Image map(1, 2, 3, 0.0f);
    std::copy(&value.x, &value.x + 3, map.texel(0, 0));
    return Environment(std::move(map), rotation, "value");
}

Environment Environment::rotated(float rotation) const {
    Environment copy = *this;
    copy.rotation_ = rotation;
    return copy;
}

void Environment::buildDistribution() {
    const int w = map_.width;
    texel_weight_.assign(size_t(rows_) * w, 0.0f);
    column_cdf_.assign(size_t(rows_) * (w + 1), 0.0);
    row_cdf_.assign(size_t(rows_) + 1, 0.0);
    for (int j = 0; j < rows_; ++j) {
        const double band = rowSolidAngleBand(j, map_.height) * 2.0 * kPi / w;
        double* cdf = &column_cdf_[size_t(j) * (w + 1)];
        for (int i = 0; i < w; ++i) {
            const float* t = map_.texel(i, j);
            const double weight = std::max({t[0], t[1], t[2]}) * band;
            texel_weight_[size_t(j) * w + i] = float(weight);
            cdf[i + 1] = cdf[i] + weight;
        }
        row_cdf_[size_t(j) + 1] = row_cdf_[size_t(j)] + cdf[w];
    }
    total_weight_ = row_cdf_[size_t(rows_)];
}

int Environment::texelColumn(float phi_map) const {
    return std::min(int(wrapAngle(phi_map) / (2.0f * kPi) * float(map_.width)), map_.width - 1);
}

glm::vec3 Environment::radiance(const glm::vec3& w) const {
    if (w.z <= 0.0f) return glm::vec3(0.0f);
    if (uniform_) return uniform_value_;
    float theta, phi;
    sphericalAngles(w, theta, phi);
    const int j = std::min(int(theta / kPi * float(map_.height)), rows_ - 1);
    const float* t = map_.texel(texelColumn(phi - rotation_), j);
    return {t[0], t[1], t[2]};
}

namespace {

// Index k with cdf[k] <= x < cdf[k + 1] among entries of positive width, and x's position
// within it in [0, 1).
int pickInterval(const double* cdf, int n, double x, double* remapped) {
    const int k = std::clamp(int(std::upper_bound(cdf, cdf + n + 1, x) - cdf) - 1, 0, n - 1);
    const double width = cdf[k + 1] - cdf[k];
    *remapped = width > 0.0 ? std::clamp((x - cdf[k]) / width, 0.0, 1.0 - 1e-12) : 0.5;
    return k;
}

}  // namespace

float Environment::sample(const glm::vec2& xi, glm::vec3* w) const {
    if (black()) return 0.0f;
    const int width = map_.width;
    double fy, fx;
    const int j = pickInterval(row_cdf_.data(), rows_, double(xi.y) * total_weight_, &fy);
    const double* cdf = &column_cdf_[size_t(j) * (width + 1)];
    const int i = pickInterval(cdf, width, double(xi.x) * cdf[width], &fx);
    // Uniform in solid angle within the texel: phi uniform, cos(theta) uniform over the band.
    const double cos0 = std::cos(kPi * double(j) / map_.height);
    const double cos1 = std::cos(kPi * double(j + 1) / map_.height);
    const double cos_theta = cos0 - fy * (cos0 - cos1);
    const double sin_theta = std::sqrt(std::max(0.0, 1.0 - cos_theta * cos_theta));
    const double phi = 2.0 * kPi * (i + fx) / width + rotation_;
    *w = glm::vec3(float(sin_theta * std::cos(phi)), float(sin_theta * std::sin(phi)),
                   float(cos_theta));
    return pdf(*w);
}

float Environment::pdf(const glm::vec3& w) const {
    if (w.z <= 0.0f || black()) return 0.0f;
    float theta, phi;
    sphericalAngles(w, theta, phi);
    const int j = std::min(int(theta / kPi * float(map_.height)), rows_ - 1);
    const int i = texelColumn(phi - rotation_);
    const double band = rowSolidAngleBand(j, map_.height) * 2.0 * kPi / map_.width;
    return float(double(texel_weight_[size_t(j) * map_.width + i]) / band / total_weight_);
}

glm::vec3 Environment::horizontalIrradiance() const {
    glm::dvec3 sum(0.0);
    for (int j = 0; j < rows_; ++j) {
        const double band = rowCosineIntegral(j, map_.height) * 2.0 * kPi / map_.width;
        for (int i = 0; i < map_.width; ++i) {
            const float* t = map_.texel(i, j);
            sum += glm::dvec3(t[0], t[1], t[2]) * band;
        }
    }
    return glm::vec3(sum);
}

// ---------------------------------------------------------------------------------------
// The light.environment slot

namespace {

// RGB from a file's 1..4 channels (grey replicated, alpha dropped).
Image toRgb(const Image& image, const std::string& what) {
    if (image.channels < 1 || image.channels > 4)
        throw Error(what + ": " + std::to_string(image.channels) + " channels (expected 1 to 4)");
    Image rgb(image.width, image.height, 3);
    for (size_t t = 0; t < image.texelCount(); ++t) {
        const float* s = &image.data[t * size_t(image.channels)];
        for (int c = 0; c < 3; ++c) rgb.data[t * 3 + c] = image.channels >= 3 ? s[c] : s[0];
    }
    return rgb;
}

void checkMap(const Image& map, const std::string& what) {
    if (!kEnvironmentWidth.admits(map.width) || map.height < 2 || map.width != 2 * map.height ||
        map.height % 2 != 0)
        throw Error(what + ": " + std::to_string(map.width) + " x " + std::to_string(map.height) +
                    " is not a latitude-longitude map (width = 2 x height, height even, width "
                    "at most " +
                    std::to_string(kEnvironmentWidth.max) + ")");
    const long bad = findNonFinite(map);
    if (bad >= 0) {
        const long texel = bad / 3;
        throw Error(what + ": non-finite radiance at texel (" + std::to_string(texel % map.width) +
                    ", " + std::to_string(texel / map.width) + ")");
    }
    const auto negative =
        std::find_if(map.data.begin(), map.data.end(), [](float x) { return x < 0; });
    if (negative != map.data.end()) {
        const long texel = long(negative - map.data.begin()) / 3;
        throw Error(what + ": negative radiance at texel (" + std::to_string(texel % map.width) +
                    ", " + std::to_string(texel / map.width) + ")");
    }
}

glm::vec3 readValue(const json& v, const std::string& key) {
    const bool ok_number = v.is_number() && std::isfinite(v.get<double>());
    bool ok_array = v.is_array() && (v.size() == 1 || v.size() == 3);
    if (ok_array)
        for (const auto& x : v)
            ok_array = ok_array && x.is_number() && std::isfinite(x.get<double>());
    if (!ok_number && !ok_array)
        throw Error(key + ": expected a number or [r, g, b], got " + v.dump());
    glm::vec3 rgb = ok_number ? glm::vec3(v.get<float>())
                    : v.size() == 1
                        ? glm::vec3(v[0].get<float>())
                        : glm::vec3(v[0].get<float>(), v[1].get<float>(), v[2].get<float>());
    if (rgb.x < 0 || rgb.y < 0 || rgb.z < 0 || !std::isfinite(rgb.x + rgb.y + rgb.z))
        throw Error(key + ": radiance must be finite and >= 0, got " + v.dump());
    return rgb;
}

SkyParameters readSky(Reader& r, const std::string& key) {
    SkyParameters sky;
    const json* sun = r.find("sun");
    json sun_value = json::array({30.0, 0.0});
    if (sun) {
        bool ok = sun->is_array() && sun->size() == 2;
        for (const auto& x : ok ? *sun : json::array()) ok = ok && x.is_number();
        if (!ok) throw Error(key + ".sun: expected [theta, phi] in degrees, got " + sun->dump());
        sun_value = *sun;
    }
    const double sun_theta = sun_value[0].get<double>(), sun_phi = sun_value[1].get<double>();
    if (!(sun_theta >= 0.0 && sun_theta <= 90.0) || !std::isfinite(sun_phi))
        throw Error(key + ".sun: theta must be in [0, 90] degrees and phi finite, got " +
                    sun_value.dump());
    r.out("sun") = sun_value;
    sky.sun_theta = radians(float(sun_theta));
    sky.sun_phi = radians(float(sun_phi));
    sky.turbidity = float(r.number("turbidity", 3.0, kMinTurbidity, kMaxTurbidity));
    sky.irradiance = float(r.number("irradiance", 1.0, 0.0, 1e30));
    const json* size = r.find("size");
    json size_value = json::array({256, 128});
    if (size) {
        bool ok = size->is_array() && size->size() == 2;
        for (const auto& x : ok ? *size : json::array()) ok = ok && isIntegral(x);
        if (!ok) throw Error(key + ".size: expected [W, H], got " + size->dump());
        size_value = *size;
    }
    sky.width = int(std::clamp(size_value[0].get<double>(), -1.0, 1e9));
    sky.height = int(std::clamp(size_value[1].get<double>(), -1.0, 1e9));
    r.out("size") = size_value;
    return sky;
}

}  // namespace

Environment makeEnvironment(const json& given_slot, const fs::path& base_dir, float rotation,
                            json* effective) {
    const std::string key = "light.environment";
    json out;
    const json slot =
        given_slot.is_number() || given_slot.is_array() ? json{{"value", given_slot}} : given_slot;
    Reader r(&slot, key, out,
             {"file", "value", "generator", "sun", "turbidity", "size", "irradiance"});
    const int given = int(r.find("file") != nullptr) + int(r.find("value") != nullptr) +
                      int(r.find("generator") != nullptr);
    if (given != 1)
        throw Error(key + ": expected exactly one of \"file\", \"value\" or \"generator\", got " +
                    slot.dump());
    const bool generator = r.find("generator") != nullptr;
    for (const char* k : {"sun", "turbidity", "size", "irradiance"})
        if (!generator && r.find(k))
            throw Error(key + "." + k + ": only the \"sky\" generator takes it");
    Image map;
    std::string description;
    if (const json* v = r.find("value")) {
        const glm::vec3 rgb = readValue(*v, key + ".value");
        out["value"] = json::array({rgb.x, rgb.y, rgb.z});
        map = Image(1, 2, 3, 0.0f);
        std::copy(&rgb.x, &rgb.x + 3, map.texel(0, 0));
        description = "value";
    } else if (r.find("file")) {
        fs::path path = r.text("file", "");
        if (path.is_relative()) path = base_dir / path;
        out["file"] = fs::absolute(path).lexically_normal().string();
        Image image;
        try {
            image = readImage(path);
        } catch (const Error& e) {
            throw Error(key + ".file: " + e.what());
        }
        map = toRgb(image, key + ".file " + path.string());
        checkMap(map, key + ".file " + path.string());
        description = path.filename().string();
    } else {
        const std::string name = r.text("generator", "");
        if (name != "sky") throw Error(key + ".generator: '" + name + "' is not one of sky");
        const SkyParameters sky = readSky(r, key);
        if (!kEnvironmentWidth.admits(sky.width) || sky.width != 2 * sky.height ||
            sky.height % 2 != 0)
            throw Error(key + ".size: [" + std::to_string(sky.width) + ", " +
                        std::to_string(sky.height) +
                        "] is not a latitude-longitude map (W = 2 H, H even, W in " +
                        rangeText(kEnvironmentWidth) + ")");
        map = skyMap(sky);
        description = "sky";
    }
    if (effective) *effective = out;
    return Environment(std::move(map), rotation, description);
}

// ---------------------------------------------------------------------------------------
// Discretization onto the light directions

namespace {

struct QuadratureCell {
    glm::vec3 w;
    std::array<int, 3> index;
    std::array<float, 3> weight;  // barycentric weight x the cell's solid angle
};

const std::vector<QuadratureCell>& quadratureCells() {
    static const std::vector<QuadratureCell> cells = [] {
        std::vector<QuadratureCell> out;
        out.reserve(size_t(kQuadraturePhi) * kQuadratureTheta);
        const double d_phi = 2.0 * kPi / kQuadraturePhi;
        for (int b = 0; b < kQuadratureTheta; ++b) {
            const double t0 = 0.5 * kPi * b / kQuadratureTheta;
            const double t1 = 0.5 * kPi * (b + 1) / kQuadratureTheta;
            const float theta = float(0.5 * (t0 + t1));
            const double solid_angle = (std::cos(t0) - std::cos(t1)) * d_phi;
            for (int a = 0; a < kQuadraturePhi; ++a) {
                const float phi = float((a + 0.5) * d_phi);
                QuadratureCell cell;
                cell.w = glm::vec3(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi),
                                   std::cos(theta));
                const DirectionTriple triple = nearestThree(theta, phi);
                cell.index = triple.index;
                for (int k = 0; k < 3; ++k) cell.weight[k] = float(triple.weight[k] * solid_angle);
                out.push_back(cell);
            }
        }
        return out;
    }();
    return cells;
}

}  // namespace

DirectionIrradiance directionIrradiance(const Environment& environment) {
    std::array<glm::dvec3, kDirectionCount> sum{};
    for (const QuadratureCell& cell : quadratureCells()) {
        const glm::dvec3 l(environment.radiance(cell.w));
        if (l == glm::dvec3(0.0)) continue;
        for (int k = 0; k < 3; ++k) sum[size_t(cell.index[k])] += l * double(cell.weight[k]);
    }
    DirectionIrradiance out;
    for (int i = 0; i < kDirectionCount; ++i) out[size_t(i)] = glm::vec3(sum[size_t(i)]);
    return out;
}

}  // namespace btf
