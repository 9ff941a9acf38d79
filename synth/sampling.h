// Direction samplers for the interreflection paths, with their densities.
//
// All directions are unit vectors in a local frame whose z axis is the shading normal.
// Densities are per unit solid angle (sr^-1). Random inputs xi are uniform in [0, 1).
//
//  - Cosine-weighted hemisphere (Malley's method on Shirley & Chiu's concentric disk map,
//    Shirley & Chiu 1997, "A Low Distortion Map Between Disk and Square", JGT 2(3)):
//    p(w) = cos(theta) / pi, for the diffuse lobes (Lambert, Oren-Nayar).
//  - Blinn-Phong half vector: p(h) = (s + 1) / (2 pi) cos^s(theta_h) (the normalized
//    cosine-power lobe about the normal), the importance function for
//    lighting.glsl's reflectance ks (n.h)^s.
//  - Beckmann half vector: p(h) = D(h) cos(theta_h) with the normalized Beckmann
//    distribution D(h) = exp(-tan^2 / m^2) / (pi m^2 cos^4) (Walter et al. 2007,
//    "Microfacet Models for Refraction through Rough Surfaces", EGSR, eq. 28 and 33), for
//    Cook-Torrance.
//  - Reflecting about a half vector maps densities by p(wi) = p(h) / (4 |wo.h|) (Walter et
//    al. 2007, eq. 14).
//  - LobeMixture: the one-sample mixture of a diffuse and a specular lobe that a path vertex
//    uses; its pdf() is the exact density of sample()'s accepted directions.
#pragma once

#include "core/scene.h"

#include <glm/glm.hpp>

namespace btf {

// An orthonormal frame (s, t, n) around a unit normal n, right-handed, continuous except
// where n.z changes sign (Duff et al. 2017, "Building an Orthonormal Basis, Revisited", JCGT
// 6(1)).
struct Frame {
    glm::vec3 s, t, n;
    static Frame fromNormal(const glm::vec3& n);
    glm::vec3 toLocal(const glm::vec3& w) const {
        return {glm::dot(w, s), glm::dot(w, t), glm::dot(w, n)};
    }
    glm::vec3 toWorld(const glm::vec3& w) const { return s * w.x + t * w.y + n * w.z; }
};

// Cosine-weighted direction on the upper hemisphere (z >= 0).
glm::vec3 sampleCosineHemisphere(const glm::vec2& xi);
// cos(theta) / pi for z > 0, else 0.
float cosineHemispherePdf(const glm::vec3& w);

// Blinn-Phong half vector for shininess s >= 0 (clamped to [0, 1e6]).
glm::vec3 sampleBlinnPhongHalfVector(const glm::vec2& xi, float s);
float blinnPhongHalfVectorPdf(const glm::vec3& h, float s);

// Beckmann half vector for roughness m (clamped to >= 1e-4, lighting.glsl's floor).
glm::vec3 sampleBeckmannHalfVector(const glm::vec2& xi, float m);
float beckmannHalfVectorPdf(const glm::vec3& h, float m);

// Mirror of wo about h: 2 (wo.h) h - wo.
inline glm::vec3 reflectAbout(const glm::vec3& wo, const glm::vec3& h) {
    return 2.0f * glm::dot(wo, h) * h - wo;
}

// The sampling mixture at one path vertex. The probability of the diffuse lobe follows the
// luminance of the albedo against the specular colour, kept in [0.1, 0.9] when both lobes
// exist so neither is starved (that choice changes variance only, never the mean).
class LobeMixture {
public:
    LobeMixture() = default;
    // td, ts: the texture values at the vertex (lighting.glsl's meaning).
    LobeMixture(DiffuseModel diffuse, SpecularModel specular, const glm::vec4& td,
                const glm::vec4& ts);

    // False when the vertex reflects nothing (both lobes absent or black).
    bool reflects() const {
        return diffuse_probability_ > 0.0f || specular_ != SpecularModel::None;
    }
    float diffuseProbability() const { return diffuse_probability_; }

    // Draws wi for outgoing direction wo (local frame). Returns false when the draw is
    // rejected: wi at or below the horizon, or a half vector facing away from wo. xi_lobe
    // picks the lobe, xi the direction.
    bool sample(const glm::vec3& wo, float xi_lobe, const glm::vec2& xi, glm::vec3* wi) const;
    // Density of an accepted wi (0 below the horizon). Integrates to the acceptance rate.
    float pdf(const glm::vec3& wo, const glm::vec3& wi) const;

private:
    float diffuse_probability_ = 0.0f;  // 0 when there is no diffuse lobe
    SpecularModel specular_ = SpecularModel::None;
    float exponent_ = 0.0f;  // shininess s or Beckmann m, clamped as above
};

}  // namespace btf
