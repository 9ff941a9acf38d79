// Curved base surfaces: parameter validation, the analytic frames of the torus and the sphere,
// and their tessellation (core/base_surface.h).
#include "core/base_surface.h"

#include "core/error.h"
#include "core/limits.h"
#include "core/names.h"
#include "core/package.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>

namespace btf {

namespace {

using nlohmann::json;

constexpr double kTwoPi = 6.283185307179586;
constexpr double kPiD = 3.141592653589793;
constexpr int kMaxSegments = 65536;

std::string key(const std::string& name) {
    return "base.params." + name;
}

std::string numberText(double x) {
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%.10g", x);
    return buffer;
}

// Reads base.params for one shape: refuses keys the shape does not take, fills defaults.
class ParamReader {
public:
    ParamReader(const json& params, BaseShape shape, std::vector<std::string> known)
        : params_(params), effective_(json::object()) {
        for (const auto& [name, value] : params.items()) {
            if (std::find(known.begin(), known.end(), name) != known.end()) continue;
            std::string list;
            for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
            throw Error(
                key(name) + ": unknown key for a " + toString(shape) +
                (list.empty() ? " base (it takes no parameters)" : " base (known: " + list + ")"));
        }
    }

    // A finite number > 0.
    double positive(const std::string& name, double fallback) {
        const auto it = params_.find(name);
        double x = fallback;
        if (it != params_.end()) {
            if (!it->is_number()) throw Error(key(name) + ": expected a number, got " + it->dump());
            x = it->get<double>();
            if (!std::isfinite(x) || x <= 0.0)
                throw Error(key(name) + ": expected a finite number > 0, got " + it->dump());
        }
        effective_[name] = x;
        return x;
    }

    // [integer >= 1, integer >= 1].
    glm::vec2 repeat(const glm::ivec2& fallback) {
        const auto it = params_.find("repeat");
        if (it == params_.end()) {
            effective_["repeat"] = {fallback.x, fallback.y};
            return glm::vec2(fallback);
        }
        const std::string expected = key("repeat") + ": expected [U, V] with whole numbers in 1.." +
                                     std::to_string(kBaseRepeat.max) + ", got " + it->dump();
        if (!it->is_array() || it->size() != 2) throw Error(expected);
        glm::vec2 out;
        for (int k = 0; k < 2; ++k) {
            const json& n = (*it)[k];
            if (!n.is_number()) throw Error(expected);
            const double x = n.get<double>();
            if (!(x >= double(kBaseRepeat.min) && x <= double(kBaseRepeat.max) &&
                  x == std::floor(x)))
                throw Error(expected);
            out[k] = float(x);
        }
        effective_["repeat"] = {int(out.x), int(out.y)};
        return out;
    }

    // The parameters read so far with their defaults filled in.
    const json& effective() const { return effective_; }

private:
    const json& params_;
    json effective_;
};

// (cos, sin) of the angle, exact at the multiples of a quarter turn that tessellations and
// tests hit, so that seams and poles land on the same points from both sides.
glm::dvec2 cosSin(double turns) {
    const double quarters = turns * 4.0;
    if (quarters == std::floor(quarters)) {
        // fmod, not an integer cast: any finite double is a valid input.
        double q = std::fmod(quarters, 4.0);
        if (q < 0.0) q += 4.0;
        switch (int(q)) {
            case 0:
                return {1.0, 0.0};
            case 1:
                return {0.0, 1.0};
            case 2:
                return {-1.0, 0.0};
            default:
                return {0.0, -1.0};
        }
    }
    return {std::cos(kTwoPi * turns), std::sin(kTwoPi * turns)};
}

}  // namespace

BaseSurface BaseSurface::fromPackage(const PackageInfo& info) {
    const json params = json::parse(info.base_params, nullptr, false);
    if (!params.is_object())
        throw Error("btf:base_params is \"" + info.base_params + "\", not a JSON object");
    return make(info.base_shape, params, info.tiled);
}

BaseSurface BaseSurface::fromScene(const Scene& scene) {
    return make(scene.base, scene.base_params, scene.tiled);
}

BaseSurface BaseSurface::make(BaseShape shape, const json& params, bool tiled) {
    if (!params.is_object()) throw Error("base.params: expected an object, got " + params.dump());
    BaseSurface s;
    s.shape_ = shape;
    switch (shape) {
        case BaseShape::Plane: {
            ParamReader(params, shape, {});
            s.repeat_ = glm::vec2(1.0f);
            s.height_scale_ = 1.0f;
            s.params_ = json::object();
            return s;
        }
        case BaseShape::Torus: {
            ParamReader r(params, shape, {"major_radius", "minor_radius", "repeat"});
            const double major = r.positive("major_radius", 1.0);
            const double minor = r.positive("minor_radius", 0.4);
            // r >= R would make the tube pass through the axis (a horn or spindle torus):
            // the parametrization is no longer one-to-one and the inner frames degenerate.
            if (minor >= major)
                throw Error(key("minor_radius") + ": " + numberText(minor) +
                            " must be smaller than major_radius (" + numberText(major) + ")");
            s.repeat_ = r.repeat({8, 3});
            s.major_radius_ = float(major);
            s.minor_radius_ = float(minor);
            // Area of the torus: 4 pi^2 R r.
            s.height_scale_ =
                float(std::sqrt(kTwoPi * kTwoPi * major * minor / (s.repeat_.x * s.repeat_.y)));
            s.params_ = r.effective();
            break;
        }
        case BaseShape::Sphere: {
            ParamReader r(params, shape, {"radius", "repeat"});
            const double radius = r.positive("radius", 1.0);
            s.repeat_ = r.repeat({8, 4});
            s.major_radius_ = float(radius);
            // Area of the sphere: 4 pi R^2.
            s.height_scale_ =
                float(std::sqrt(4.0 * kPiD * radius * radius / (s.repeat_.x * s.repeat_.y)));
            s.params_ = r.effective();
            break;
        }
    }
    // A curved base wraps the field around itself (thesis 4.3.1): only a tiled field joins
    // at the seams, and only a tiled BTF has no empty border to show there.
    if (!tiled)
        throw Error(std::string("tiled: a ") + toString(shape) +
                    " base needs \"tiled\": true (the height field wraps around the surface)");
    return s;
}

BaseFrame BaseSurface::frame(glm::vec2 uv) const {
    BaseFrame f;
    // A non-finite coordinate has no point; take the origin of texture space (no NaN out).
    const double u = std::isfinite(uv.x) ? uv.x : 0.0;
    const double v = std::isfinite(uv.y) ? uv.y : 0.0;
    if (shape_ == BaseShape::Plane) {
        f.position = glm::vec3(float(u - 0.5), float(v - 0.5), 0.0f);
        f.normal = {0.0f, 0.0f, 1.0f};
        f.tangent = {1.0f, 0.0f, 0.0f};
        f.bitangent = {0.0f, 1.0f, 0.0f};
        f.scale = glm::vec2(1.0f);
        return f;
    }
    // Angle a around the z axis (both shapes), b in the meridian plane from the equator.
    const glm::dvec2 a = cosSin(u / repeat_.x);
    glm::dvec2 b;   // (cos b, sin b)
    double ring;    // distance of the point from the z axis
    double centre;  // distance of the meridian circle's centre from the z axis
    double radius;  // radius of the meridian circle
    double db_dv;   // radians of b per unit v
    if (shape_ == BaseShape::Torus) {
        b = cosSin(v / repeat_.y);
        centre = major_radius_;
        radius = minor_radius_;
        db_dv = kTwoPi / repeat_.y;
    } else {
        // Latitude pi v / repeat.y - pi / 2 in turns; v is clamped to the poles (the sphere's
        // texture space ends there; past a pole the frame would turn over).
        const double vc = std::clamp(v, 0.0, double(repeat_.y));
        b = cosSin(0.5 * vc / repeat_.y - 0.25);
        centre = 0.0;
        radius = major_radius_;
        db_dv = kPiD / repeat_.y;
    }
    ring = centre + radius * b.x;
    const glm::dvec3 normal(b.x * a.x, b.x * a.y, b.y);
    f.position = glm::vec3(glm::dvec3(ring * a.x, ring * a.y, radius * b.y));
    f.normal = glm::vec3(normal);
    // dP/du = ring * (2 pi / repeat.x) * (-sin a, cos a, 0): its direction does not depend on
    // ring, which is what makes the pole limit (ring = 0) the same direction.
    f.tangent = glm::vec3(float(-a.y), float(a.x), 0.0f);
    // normal x tangent = (-sin b cos a, -sin b sin a, cos b) = dP/dv / |dP/dv|.
    f.bitangent = glm::vec3(glm::dvec3(-b.y * a.x, -b.y * a.y, b.x));
    // ring >= 0 for the torus (r < R) and the sphere (|b| <= pi / 2; the abs only absorbs
    // rounding of cos at the poles).
    f.scale = glm::vec2(float(std::abs(ring) * kTwoPi / repeat_.x), float(radius * db_dv));
    return f;
}

glm::vec2 BaseSurface::curvature(glm::vec2 uv) const {
    switch (shape_) {
        case BaseShape::Plane:
            return glm::vec2(0.0f);
        case BaseShape::Sphere:
            return glm::vec2(1.0f / major_radius_);
        case BaseShape::Torus: {
            const double v = std::isfinite(uv.y) ? uv.y : 0.0;
            const double cos_b = cosSin(v / repeat_.y).x;
            // R + r cos b >= R - r > 0 (validated r < R).
            return glm::vec2(float(cos_b / (major_radius_ + minor_radius_ * cos_b)),
                             1.0f / minor_radius_);
        }
    }
    return glm::vec2(0.0f);
}

glm::vec3 BaseSurface::displaced(glm::vec2 uv, float h) const {
    const BaseFrame f = frame(uv);
    return f.position + (height_scale_ * h) * f.normal;
}

BaseMesh BaseSurface::tessellate(int segments_u, int segments_v) const {
    if (segments_u < 1 || segments_u > kMaxSegments || segments_v < 1 || segments_v > kMaxSegments)
        throw Error("base mesh: segments " + std::to_string(segments_u) + " x " +
                    std::to_string(segments_v) + " outside 1.." + std::to_string(kMaxSegments));
    const size_t columns = size_t(segments_u) + 1, rows = size_t(segments_v) + 1;
    // The indices are 32-bit: 65536 x 65536 segments would wrap them.
    if (columns * rows > size_t(UINT32_MAX))
        throw Error("base mesh: segments " + std::to_string(segments_u) + " x " +
                    std::to_string(segments_v) + " need more vertices than 32-bit indices reach");
    const bool wrap_u = curved();
    const bool wrap_v = shape_ == BaseShape::Torus;
    BaseMesh mesh;
    mesh.positions.reserve(columns * rows);
    mesh.normals.reserve(columns * rows);
    mesh.tangents.reserve(columns * rows);
    mesh.uvs.reserve(columns * rows);
    for (int j = 0; j <= segments_v; ++j) {
        for (int i = 0; i <= segments_u; ++i) {
            const glm::vec2 uv(repeat_.x * float(i) / float(segments_u),
                               repeat_.y * float(j) / float(segments_v));
            // Seam vertices take the frame of the first column / row so that both sides of a
            // seam meet at bit-identical points (a watertight mesh).
            const glm::vec2 at(wrap_u && i == segments_u ? 0.0f : uv.x,
                               wrap_v && j == segments_v ? 0.0f : uv.y);
            const BaseFrame f = frame(at);
            mesh.positions.push_back(f.position);
            mesh.normals.push_back(f.normal);
            mesh.tangents.push_back(f.tangent);
            mesh.uvs.push_back(uv);
        }
    }
    mesh.indices.reserve(size_t(segments_u) * size_t(segments_v) * 6);
    for (int j = 0; j < segments_v; ++j) {
        for (int i = 0; i < segments_u; ++i) {
            const uint32_t c00 = uint32_t(size_t(j) * columns + size_t(i));
            const uint32_t c10 = c00 + 1;
            const uint32_t c01 = c00 + uint32_t(columns);
            const uint32_t c11 = c01 + 1;
            // (u, v, normal) is right-handed, so counter-clockwise in (u, v) is
            // counter-clockwise seen from outside.
            mesh.indices.insert(mesh.indices.end(), {c00, c10, c11, c00, c11, c01});
        }
    }
    return mesh;
}

float BaseSurface::boundingRadius(float max_h) const {
    const float lift = height_scale_ * std::max(max_h, 0.0f);
    switch (shape_) {
        case BaseShape::Plane:
            return std::sqrt(0.5f + lift * lift);  // a corner of the box
        case BaseShape::Torus:
            return major_radius_ + minor_radius_ + lift;
        case BaseShape::Sphere:
            return major_radius_ + lift;
    }
    return 0.0f;
}

}  // namespace btf
