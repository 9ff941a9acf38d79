#include "synth/sampling.h"

#include "core/math.h"

#include <algorithm>
#include <cmath>

namespace btf {
namespace {

constexpr float kMaxShininess = 1e6f;
// lighting.glsl's kLightingMinRoughness: the BRDF never uses a smaller m.
constexpr float kMinRoughness = 1e-4f;
// Below this |wo.h| the half-vector Jacobian 1 / (4 |wo.h|) has no float value worth
// sampling (the reflected direction is then within 1e-4 degrees of -wo, below the horizon).
constexpr float kMinCosHalf = 1e-7f;

float luminance(const glm::vec3& rgb) {
    return std::max(0.2126f * rgb.x + 0.7152f * rgb.y + 0.0722f * rgb.z, 0.0f);
}

// A unit vector from cos(theta) and phi about +z.
glm::vec3 fromCosTheta(float cos_theta, float phi) {
    const float sin_theta = std::sqrt(std::max(0.0f, 1.0f - cos_theta * cos_theta));
    return {sin_theta * std::cos(phi), sin_theta * std::sin(phi), cos_theta};
}

}  // namespace

Frame Frame::fromNormal(const glm::vec3& n) {
    // Duff et al. 2017, listing 3.
    const float sign = std::copysign(1.0f, n.z);
    const float a = -1.0f / (sign + n.z);
    const float b = n.x * n.y * a;
    return {glm::vec3(1.0f + sign * n.x * n.x * a, sign * b, -sign * n.x),
            glm::vec3(b, sign + n.y * n.y * a, -n.y), n};
}

glm::vec3 sampleCosineHemisphere(const glm::vec2& xi) {
    // Concentric map of [0,1)^2 onto the unit disk, then lift to the hemisphere (Malley).
    const float ox = 2.0f * xi.x - 1.0f;
    const float oy = 2.0f * xi.y - 1.0f;
    float r = 0.0f, phi = 0.0f;
    if (ox != 0.0f || oy != 0.0f) {
        if (std::abs(ox) > std::abs(oy)) {
            r = ox;
            phi = (kPi / 4.0f) * (oy / ox);
        } else {
            r = oy;
            phi = (kPi / 2.0f) - (kPi / 4.0f) * (ox / oy);
        }
    }
    const float dx = r * std::cos(phi);
    const float dy = r * std::sin(phi);
    // r^2 <= 1 up to rounding; the clamp keeps the square root real
    const float z = std::sqrt(std::max(0.0f, 1.0f - dx * dx - dy * dy));
    return {dx, dy, z};
}

float cosineHemispherePdf(const glm::vec3& w) {
    return w.z > 0.0f ? w.z * kInvPi : 0.0f;
}

glm::vec3 sampleBlinnPhongHalfVector(const glm::vec2& xi, float s) {
    s = std::clamp(s, 0.0f, kMaxShininess);
    // Inverse CDF of cos(theta) for p(h) ~ cos^s: F(c) = 1 - c^(s+1). Using 1 - xi keeps the
    // base in (0, 1], so c > 0 and the half vector stays strictly above the horizon.
    const float cos_theta = std::pow(1.0f - xi.x, 1.0f / (s + 1.0f));
    return fromCosTheta(cos_theta, 2.0f * kPi * xi.y);
}

float blinnPhongHalfVectorPdf(const glm::vec3& h, float s) {
    if (h.z <= 0.0f) return 0.0f;
    s = std::clamp(s, 0.0f, kMaxShininess);
    return (s + 1.0f) * (0.5f * kInvPi) * std::pow(std::min(h.z, 1.0f), s);
}

glm::vec3 sampleBeckmannHalfVector(const glm::vec2& xi, float m) {
    m = std::max(m, kMinRoughness);
    // Walter et al. 2007 eq. 28: tan^2(theta) = -m^2 log(1 - xi). log1p keeps small xi exact.
    const float tan2 = -m * m * std::log1p(-xi.x);
    const float cos_theta = 1.0f / std::sqrt(1.0f + tan2);
    return fromCosTheta(cos_theta, 2.0f * kPi * xi.y);
}

float beckmannHalfVectorPdf(const glm::vec3& h, float m) {
    if (h.z <= 0.0f) return 0.0f;
    m = std::max(m, kMinRoughness);
    const float m2 = m * m;
    const float cos2 = h.z * h.z;
    // sin^2 from the tangent components, not 1 - cos^2, which cancels to noise near the pole
    const float sin2 = h.x * h.x + h.y * h.y;
    // exp(-x) for x >= 0 cannot overflow; cos2 > 0 here
    const float d = std::exp(-sin2 / (cos2 * m2)) / (kPi * m2 * cos2 * cos2);
    return d * h.z;
}

LobeMixture::LobeMixture(DiffuseModel diffuse, SpecularModel specular, const glm::vec4& td,
                         const glm::vec4& ts) {
    const float diffuse_weight = diffuse == DiffuseModel::None ? 0.0f : luminance(glm::vec3(td));
    const float specular_weight = specular == SpecularModel::None ? 0.0f : luminance(glm::vec3(ts));
    if (diffuse_weight <= 0.0f && specular_weight <= 0.0f) return;  // reflects nothing
    specular_ = specular_weight > 0.0f ? specular : SpecularModel::None;
    if (specular_ == SpecularModel::None) {
        diffuse_probability_ = 1.0f;
    } else if (diffuse_weight <= 0.0f) {
        diffuse_probability_ = 0.0f;
    } else {
        diffuse_probability_ =
            std::clamp(diffuse_weight / (diffuse_weight + specular_weight), 0.1f, 0.9f);
    }
    exponent_ = specular_ == SpecularModel::BlinnPhong ? std::clamp(ts.w, 0.0f, kMaxShininess)
                                                       : std::max(ts.w, kMinRoughness);
}

bool LobeMixture::sample(const glm::vec3& wo, float xi_lobe, const glm::vec2& xi,
                         glm::vec3* wi) const {
    if (!reflects()) return false;
    if (xi_lobe < diffuse_probability_) {
        *wi = sampleCosineHemisphere(xi);
        return wi->z > 0.0f;
    }
    const glm::vec3 h = specular_ == SpecularModel::BlinnPhong
                            ? sampleBlinnPhongHalfVector(xi, exponent_)
                            : sampleBeckmannHalfVector(xi, exponent_);
    const float cos_oh = glm::dot(wo, h);
    if (cos_oh <= kMinCosHalf) return false;
    *wi = reflectAbout(wo, h);
    return wi->z > 0.0f;
}

float LobeMixture::pdf(const glm::vec3& wo, const glm::vec3& wi) const {
    if (wi.z <= 0.0f || !reflects()) return 0.0f;
    float p = diffuse_probability_ * cosineHemispherePdf(wi);
    if (specular_ != SpecularModel::None && diffuse_probability_ < 1.0f) {
        const glm::vec3 sum = wo + wi;
        const float len2 = glm::dot(sum, sum);
        // wi = -wo: no half vector (and sample() never returns it)
        if (len2 > 1e-12f) {
            const glm::vec3 h = sum / std::sqrt(len2);
            const float cos_oh = glm::dot(wo, h);
            if (cos_oh > kMinCosHalf) {
                const float p_h = specular_ == SpecularModel::BlinnPhong
                                      ? blinnPhongHalfVectorPdf(h, exponent_)
                                      : beckmannHalfVectorPdf(h, exponent_);
                p += (1.0f - diffuse_probability_) * p_h / (4.0f * cos_oh);
            }
        }
    }
    return p;
}

}  // namespace btf
