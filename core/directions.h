// Direction sets (README, "Directions") and lookups into them (thesis 4.1.1, 4.1.4).
//
// A set is data: theta rings, each with a phi count and a phi offset, indexed theta-major
// with phi ascending from the ring's offset; ring 0 is the one direction at the pole. The
// same set serves views and lights. Three are named: the thesis's 81 (table 3.2a, the
// default), UBO2003/UTIA's 81 and UBO2014's 151. A package stores its set in btf:directions
// (DirectionSet::attribute) and every loop over directions takes the count from there.
#pragma once

#include "core/image.h"

#include <glm/glm.hpp>

#include <array>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

// The rings as the shaders have them (the rest of the shared code: core/shared_glsl.h).
namespace btf::glsl {
#include "shaders/directions.glsl"
}  // namespace btf::glsl

namespace btf {

using glsl::kDirectionCount;  // the default (thesis) set's size
using glsl::kMaxDirectionRings;
using glsl::kMaxDirections;

struct Direction {
    float theta;  // radians from the normal
    float phi;    // radians from +x towards +y, in [0, 2 pi)
    glm::vec3 vector() const;
};

// The three directions of the set around a query, with barycentric weights: non-negative,
// summing to 1, and reproducing the query where it lies inside their spherical triangle.
struct DirectionTriple {
    std::array<int, 3> index;
    std::array<float, 3> weight;
};

// One theta ring: phi_count directions at phi = offset + 360 j / phi_count degrees.
struct DirectionRing {
    float theta_degrees = 0.0f;
    int phi_count = 1;
    float phi_offset_degrees = 0.0f;
    bool operator==(const DirectionRing& o) const {
        return theta_degrees == o.theta_degrees && phi_count == o.phi_count &&
               phi_offset_degrees == o.phi_offset_degrees;
    }
};

struct DirectionTables;  // core/directions.cpp: the triangulation and its lookup lists

// A direction set: a cheap value (copies share the built tables).
class DirectionSet {
public:
    DirectionSet();  // the thesis's set, "ecke2012-81"
    // Validates (ring 0 one direction at theta 0; theta rising, below 90 degrees; at most
    // kMaxDirectionRings rings and kMaxDirections directions; a triangulation that tiles
    // the cap) and builds the tables. Throws Error naming the problem.
    DirectionSet(std::string name, std::vector<DirectionRing> rings);

    // "ecke2012-81": theta 0, 17, 34, 51, 68, 85 with 1, 6, 12, 18, 20, 24 phis (default);
    // "ubo2003-81": theta 0, 15, 30, 45, 60, 75 with 1, 6, 12, 18, 20, 24 phis (UBO2003, UTIA);
    // "ubo2014-151": Bonn's dome 1, 10 rings with phi offsets (README, "Directions").
    static const DirectionSet& thesis();
    static const DirectionSet& ubo2003();
    static const DirectionSet& ubo2014();
    static const std::vector<std::string>& knownNames();
    // A named set; throws Error("unknown direction set \"X\" (known: ...)").
    static DirectionSet named(std::string_view name);
    // The set of a btf:directions attribute (attribute()): a known name must carry its own
    // rings; another name is a set its rings define. Throws Error naming what is wrong.
    static DirectionSet fromAttribute(std::string_view text);
    // "NAME: theta 0,17,... deg with 1,6,... phi steps[, phi offsets 0,15,... deg],
    // theta-major, phi ascending from 0" (the offsets only where one is not 0).
    std::string attribute() const;

    const std::string& name() const;
    const std::vector<DirectionRing>& rings() const;
    int ringCount() const;
    int ringStart(int ring) const;  // index of the ring's first direction
    int count() const;              // number of directions
    bool isThesis() const;          // the default set (same rings)

    // Direction `index` in [0, count()); throws Error outside.
    Direction direction(int index) const;
    const std::vector<Direction>& directions() const;  // all, in index order
    // Index of a direction within tolerance_degrees of (theta, phi) in degrees (phi wraps),
    // or -1: how an image set's file names find their direction.
    int find(float theta_degrees, float phi_degrees, float tolerance_degrees = 0.5f) const;

    // Index of the direction closest (largest dot product) to (theta, phi), radians. theta
    // is clamped to [0, pi/2]; phi may be any value (wraps). The shaders' function
    // (directions.glsl), whose ring points are float ones: they can differ from
    // direction(i).vector() in the last bit.
    int nearest(float theta, float phi) const;
    int nearest(const glm::vec3& w) const;
    // The triangle of the set's triangulation holding the query, with its weights.
    DirectionTriple nearestThree(float theta, float phi) const;
    // The index-map texture (thesis fig. 4.1, 4.3): width x height texels over phi in
    // [0, 2 pi) (x) and theta in [0, pi/2] (y, row 0 = theta 0), 6 channels: the three
    // indices (as floats) and their weights, sampled at texel centres.
    Image buildIndexMap(int width, int height) const;
    // The rings as the shaders' DirectionRings (the Btf uniform block).
    glsl::DirectionRings shaderRings() const;

    // Same rings (the name is a label).
    bool operator==(const DirectionSet& o) const;
    bool operator!=(const DirectionSet& o) const { return !(*this == o); }

private:
    static DirectionSet parseAttribute(std::string_view text);
    std::shared_ptr<const DirectionTables> tables_;
};

// The default set's lookups (DirectionSet::thesis()).
Direction direction(int index);
const std::vector<Direction>& directions();
int nearestDirection(float theta, float phi);
int nearestDirection(const glm::vec3& w);
DirectionTriple nearestThree(float theta, float phi);
Image buildIndexMap(int width, int height);

}  // namespace btf
