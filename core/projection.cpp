// The rectifying projection (thesis section 3.2.2, eq. 3.6-3.9).
//
// Our form, for every phi at once: the volume point (u, v, h) slides along the view
// direction onto the base plane, (U, V) = (u - tx h, v - ty h), and the bounding box of the
// projected volume (the unit square at h = 0 and its copy shifted by -(tx, ty) depth at the
// top) is mapped onto [0, 1]^2 axis by axis, keeping orientation (x follows u, y follows v).
//
// The thesis's eq. 3.9 is the same map for 0 <= phi <= 90 degrees, written as a 4 x 4 matrix
// applied to a row vector (u, v, z, 1) with z = h / depth the height fraction (z = 1 on top),
// producing (x, y) with (0, 0) the lower left of the image. Its ratios are
// d / b = depth tan(theta) cos(phi) and c / a = depth tan(theta) sin(phi) (from eq. 3.6-3.8:
// tan(alpha) + tan(beta) = cos(theta) (tan(phi) + cot(phi))), so the thesis's
// x = (b u + d (1 - z)) / (b + d) is our sx (u - tx h) + ox. For other quadrants the thesis
// rotates the image to keep a fixed corner at the lower left; we do not (README, "Rectified images": x follows
// u in every view), so only 0 <= phi <= 90 degrees is compared.
#include "core/projection.h"

#include "core/error.h"
#include "core/math.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace btf {
namespace {

constexpr double kPiDouble = 3.14159265358979323846;

// Grazing views: tan(theta) is clamped to 1000 (theta ~ 89.94 degrees). The projected volume
// is then 1 + 1000 depth wide; beyond that the shear would swamp float precision in apply()
// (and tan(pi/2) is unbounded), so steeper views are rendered as this one.
constexpr double kMaxTanTheta = 1000.0;

void checkView(float theta, float phi, float depth, const char* what) {
    if (!std::isfinite(theta) || !std::isfinite(phi) || !std::isfinite(depth)) {
        throw Error(std::string(what) + ": non-finite view or depth");
    }
    // A little slack above pi/2 for callers that compute 90 degrees in float.
    if (theta < 0.0f || theta > 0.5f * kPi + 1e-5f) {
        throw Error(std::string(what) + ": view theta " + std::to_string(degrees(theta)) +
                    " degrees outside [0, 90]");
    }
    if (depth < 0.0f) {
        throw Error(std::string(what) + ": negative depth " + std::to_string(depth));
    }
}

// tan(theta) with theta limited to atan(kMaxTanTheta) (clamping the angle, not the tangent,
// also keeps the slack above pi/2 from wrapping tan to large negative values).
double clampedTan(double theta) {
    static const double max_theta = std::atan(kMaxTanTheta);
    return std::tan(std::min(theta, max_theta));
}

// cos(phi), sin(phi) below 1e-6 become 0: a float phi near 90, 180, 270 or 360 degrees is
// off by up to ~2.4e-7 rad (half an ulp near 2 pi), and that rounding must not shear an
// axis-aligned view (a float 90 degrees would move the top corner off the lower left by
// tan(theta) depth 4e-8). The snap moves tx, ty by at most 1e-6 tan(theta).
double snapToZero(double value) {
    return std::abs(value) < 1e-6 ? 0.0 : value;
}

}  // namespace

RectifyingProjection RectifyingProjection::fromParameters(const std::array<float, 6>& p) {
    for (float value : p) {
        if (!std::isfinite(value)) throw Error("projection parameters: non-finite value");
    }
    // unproject() divides by the scales, and a non-positive scale would mirror the image.
    if (!(p[0] > 0.0f) || !(p[1] > 0.0f)) {
        throw Error("projection parameters: scales sx, sy must be positive");
    }
    RectifyingProjection r;
    r.sx = p[0];
    r.sy = p[1];
    r.tx = p[2];
    r.ty = p[3];
    r.ox = p[4];
    r.oy = p[5];
    return r;
}

RectifyingProjection rectifyingProjection(float theta, float phi, float depth) {
    checkView(theta, phi, depth, "rectifyingProjection");
    // Double inside: tx, ty are near zero for cos(phi), sin(phi) near zero (phi = 90 degrees
    // in float has cos = -4e-8), and the box below must then still come out as [0, 1].
    const double tan_theta = clampedTan(double(theta));
    const double tx = tan_theta * snapToZero(std::cos(double(phi)));
    const double ty = tan_theta * snapToZero(std::sin(double(phi)));
    // Projected volume along one axis: [0, 1] at h = 0 and [-t depth, 1 - t depth] on top.
    auto fit = [depth](double t, float& scale, float& offset) {
        const double shift = -t * double(depth);
        const double lo = std::min(0.0, shift);
        const double width = 1.0 + std::abs(shift);  // >= 1, so the division is safe
        scale = float(1.0 / width);
        offset = float(-lo / width);
    };
    RectifyingProjection r;
    r.tx = float(tx);
    r.ty = float(ty);
    fit(tx, r.sx, r.ox);
    fit(ty, r.sy, r.oy);
    return r;
}

RectifyingProjection tiledProjection(float theta, float phi, float depth) {
    RectifyingProjection r = rectifyingProjection(theta, phi, depth);
    // x = u - tx (h - depth): the top maps to (u, v), deeper points shift along the view's
    // projection. The offsets are tan(theta) depth: float holds them to ~1e-7 of a period at
    // the set's steepest view (tan 85 degrees = 11.4), ~1e-5 even at the grazing clamp
    // (1000 depth), far below a texel either way.
    r.sx = r.sy = 1.0f;
    r.ox = r.tx * depth;
    r.oy = r.ty * depth;
    return r;
}

RectifyingProjection viewProjection(float theta, float phi, float depth, bool tiled) {
    return tiled ? tiledProjection(theta, phi, depth) : rectifyingProjection(theta, phi, depth);
}

std::array<std::array<float, 4>, 4> thesisProjectionMatrix(float theta, float phi, float depth) {
    checkView(theta, phi, depth, "thesisProjectionMatrix");
    // The thesis derives the matrix for 0 <= phi <= 90 degrees; clamp in double so a float
    // 90 degrees (slightly above pi/2) does not flip the sign of cos(phi).
    const double phi_r = std::clamp(double(phi), 0.0, 0.5 * kPiDouble);
    // The same grazing clamp as rectifyingProjection, so both stay finite and comparable.
    const double theta_r = std::atan(clampedTan(double(theta)));
    const double cos_theta = std::cos(theta_r), sin_theta = std::sin(theta_r);

    // Fig. 3.7: the quad's angles after rotating by phi and tilting by theta.
    const double alpha = std::atan(std::tan(phi_r) * cos_theta);
    const double beta = std::atan(std::tan(0.5 * kPiDouble - phi_r) * cos_theta);
    // a = cos(phi) / cos(alpha), b = sin(phi) / cos(beta). At phi = 90 (resp. 0) degrees both
    // numerator and denominator vanish; there a (resp. b) takes its limit cos(theta), since
    // cos(alpha) -> cos(phi) / cos(theta) as phi -> 90 degrees.
    constexpr double kLimit = 1e-6;
    const double a = std::cos(phi_r) > kLimit ? std::cos(phi_r) / std::cos(alpha) : cos_theta;
    const double b = std::sin(phi_r) > kLimit ? std::sin(phi_r) / std::cos(beta) : cos_theta;
    // Eq. 3.6-3.8 (law of sines in fig. 3.8). alpha + beta lies in (0, pi/2]: it tends to 0
    // only as theta -> 90 degrees, which the tan clamp above keeps away from.
    const double sin_sum = std::sin(alpha + beta);
    const double c = depth * sin_theta / sin_sum * std::sin(0.5 * kPiDouble - beta);
    const double d = depth * sin_theta / sin_sum * std::sin(0.5 * kPiDouble - alpha);

    // Eq. 3.9 as printed (rows), row vector (u, v, z, 1) times the matrix. The extracted text
    // shows 0 as the last entry of the last row; a homogeneous matrix needs 1 there to keep
    // w = 1. It does not change x or y, the only outputs the thesis uses (t = proj * p).
    const double bd = b + d, ac = a + c;  // >= cos(theta) > 0 after the clamp
    std::array<std::array<float, 4>, 4> m{};
    m[0] = {float(b / bd), 0.0f, 0.0f, 0.0f};
    m[1] = {0.0f, float(a / ac), 0.0f, 0.0f};
    m[2] = {float(-d / bd), float(-c / ac), 0.0f, 0.0f};
    m[3] = {float(d / bd), float(c / ac), 0.0f, 1.0f};
    return m;
}

}  // namespace btf
