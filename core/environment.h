// Environment light: a latitude-longitude (equirectangular) radiance map around the surface,
// its importance-sampling distribution, and its discretization onto the 81 light directions
// (README, "Scenes": light.environment).
//
// Map layout: W x H RGB radiance texels (linear, >= 0). Column i covers phi in
// [2 pi i / W, 2 pi (i + 1) / W) (phi from +x toward +y, the tangent-space convention), row j
// covers theta in [pi j / H, pi (j + 1) / H) (row 0 at the zenith, +z). H is even, so the
// horizon is a texel edge. The map is piecewise constant: a direction reads the texel it falls
// in, the sampler draws in proportion to the texels, and the 81-direction weights integrate
// the same texels.
// Below the horizon lies the ground the block stands on, black: only directions with z > 0
// carry light, whatever the map's lower half holds.
// Rotation: the sky turns about +z by `rotation` (radians, counter-clockwise seen from above),
// so direction w reads the map at phi(w) - rotation.
#pragma once

#include "core/directions.h"
#include "core/image.h"
#include "core/limits.h"

#include <glm/glm.hpp>
#include <nlohmann/json.hpp>

#include <array>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace btf {

// Side limits of a radiance map: 8192 x 4096 RGB floats are 400 MB.
inline constexpr Limit kEnvironmentWidth{"light.environment width", 1, 8192};
// Environment samples per primary hit in the Embree ground truth (each one environment draw
// and one BRDF draw, combined by multiple importance sampling); 65536 caps the run time.
inline constexpr Limit kEnvironmentSamples{"light.samples", 1, 65536};

// Preetham, Shirley & Smits 1999, "A Practical Analytic Model for Daylight" (SIGGRAPH): the
// Perez sky luminance and chromaticity distributions with the paper's turbidity fits.
struct SkyParameters {
    float sun_theta = 0.5f;  // radians from the zenith, [0, pi/2]
    float sun_phi = 0.0f;    // radians
    float turbidity = 3.0f;  // [kMinTurbidity, kMaxTurbidity]
    int width = 256, height = 128;
    float irradiance = 1.0f;  // the sky's irradiance on a horizontal plane (the map's scale)
};
// The range over which Preetham et al. fit their coefficients (fig. 4 and appendix A).
inline constexpr float kMinTurbidity = 2.0f;
inline constexpr float kMaxTurbidity = 10.0f;

// Linear sRGB radiance of the Preetham sky toward unit direction w (z > 0), unscaled
// (luminance in the paper's kcd/m^2).
glm::vec3 preethamSky(const SkyParameters& sky, const glm::vec3& w);
// The whole map: W x H RGB, lower half black, scaled to sky.irradiance.
Image skyMap(const SkyParameters& sky);

class Environment {
public:
    // `map`: RGB (3 channels), width >= 1, even height >= 2, finite, >= 0 (checked by
    // makeEnvironment and fromValue; asserted here).
    Environment(Image map, float rotation, std::string description);

    // A uniform sky of radiance `value` above the horizon.
    static Environment fromValue(const glm::vec3& value, float rotation = 0.0f);

    const Image& map() const { return map_; }
    float rotation() const { return rotation_; }
    const std::string& description() const { return description_; }
    // Every texel above the horizon equals uniformValue().
    bool uniform() const { return uniform_; }
    glm::vec3 uniformValue() const { return uniform_value_; }
    // No light at all above the horizon.
    bool black() const { return total_weight_ <= 0.0; }
    Environment rotated(float rotation) const;

    // Radiance arriving from unit direction w (0 for w.z <= 0).
    glm::vec3 radiance(const glm::vec3& w) const;

    // Importance sampling (piecewise-constant 2D distribution: rows by their sin-weighted
    // maximum channel, then columns within the row; pbrt's Distribution2D). Draws a unit
    // direction with z > 0 from xi in [0, 1)^2 and returns its density per steradian (0 when
    // the environment is black: then no direction is drawn).
    float sample(const glm::vec2& xi, glm::vec3* w) const;
    // The density sample() draws w with, per steradian (0 below the horizon).
    float pdf(const glm::vec3& w) const;

    // Irradiance on a horizontal plane: sum over the texels of radiance x integral of cos
    // over the texel (exact for the piecewise-constant map).
    glm::vec3 horizontalIrradiance() const;

private:
    int texelColumn(float phi_map) const;
    void buildDistribution();

    Image map_;
    float rotation_;
    std::string description_;
    bool uniform_ = false;
    glm::vec3 uniform_value_{0.0f};
    int rows_ = 0;                     // rows above the horizon: H / 2
    std::vector<double> row_cdf_;      // rows_ + 1 entries
    std::vector<double> column_cdf_;   // rows_ x (W + 1)
    std::vector<float> texel_weight_;  // rows_ x W: max channel x sin(theta) integral
    double total_weight_ = 0.0;
};

// Reads the light.environment slot: {"file": PATH} (EXR, HDR, anything OpenImageIO reads;
// relative to base_dir), {"value": [r, g, b]} or a number, or {"generator": "sky", "sun":
// [theta, phi] (degrees), "turbidity": T, "size": [W, H], "irradiance": E}. Throws Error
// with one line naming the key or file (unknown key, bad size, NaN/Inf or negative texel).
// `effective` receives the slot with every default filled in (files stored absolute).
Environment makeEnvironment(const nlohmann::json& slot, const std::filesystem::path& base_dir,
                            float rotation, nlohmann::json* effective = nullptr);

// The environment discretized onto the light directions of the set: for each direction i,
// E_i = integral over the upper hemisphere of L(w) h_i(w) dw, where h_i are the barycentric
// weights of core/directions.h nearestThree (the hat functions the runtime interpolates
// lights with; they sum to 1 everywhere, so sum_i E_i = integral of L). A surface lit by the
// environment then reflects sum_i E_i f(l_i) cos(theta_i) V(l_i), i.e. sum_i E_i BTF(v, l_i)
// per unit E0. Midpoint quadrature on a kQuadraturePhi x kQuadratureTheta grid over the
// hemisphere, whose per-cell direction weights are computed once.
using DirectionIrradiance = std::array<glm::vec3, kDirectionCount>;
inline constexpr int kQuadraturePhi = 512;
inline constexpr int kQuadratureTheta = 128;
DirectionIrradiance directionIrradiance(const Environment& environment);

}  // namespace btf
