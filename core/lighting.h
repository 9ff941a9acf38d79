// The lighting models of shaders/lighting.glsl as C++ (GLM), for the synthesizer and tests:
// btf::glsl::shade(...), btf::glsl::diffuseReflectance(...), ... with glm vectors. The GLSL
// file is the single source; shaders/prelude.glsl makes it valid C++ (see there for the
// rules of writing such code).
//
// Preconditions (as in the GLSL): n, l, v unit vectors in tangent space, l towards the
// light, v towards the viewer. Results are radiance per unit E0 (reflectances) or radiance
// (shade), linear RGB, always finite and >= 0.
//
// Note: the GLSL side defines the macros DIFFUSE_*, SPECULAR_*, OUT, INOUT and BTF_INLINE;
// they stay defined for the includer. Every GLSL file used from C++ must be included inside
// namespace btf::glsl (its include guard keeps it out of any other namespace).
#pragma once

#include "core/scene.h"

#include <glm/glm.hpp>

namespace btf::glsl {
#include "shaders/lighting.glsl"

static_assert(DIFFUSE_NONE == static_cast<int>(DiffuseModel::None));
static_assert(DIFFUSE_LAMBERT == static_cast<int>(DiffuseModel::Lambert));
static_assert(DIFFUSE_OREN_NAYAR == static_cast<int>(DiffuseModel::OrenNayar));
static_assert(SPECULAR_NONE == static_cast<int>(SpecularModel::None));
static_assert(SPECULAR_BLINN_PHONG == static_cast<int>(SpecularModel::BlinnPhong));
static_assert(SPECULAR_COOK_TORRANCE == static_cast<int>(SpecularModel::CookTorrance));
}  // namespace btf::glsl

namespace btf {

// shade() with the scene's enums: radiance towards v, thesis eq. 3.5.
inline glm::vec3 shade(DiffuseModel diffuse_model, SpecularModel specular_model, const glm::vec3& n,
                       const glm::vec3& l, const glm::vec3& v, const glm::vec3& ta,
                       const glm::vec4& td, const glm::vec4& ts, float e0) {
    return glsl::shade(static_cast<int>(diffuse_model), static_cast<int>(specular_model), n, l, v,
                       ta, td, ts, e0);
}

}  // namespace btf
