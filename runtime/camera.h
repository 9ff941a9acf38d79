// Cameras of the runtime, in the surface's own space: the volume (u, v, h), h = depth * height,
// which is tangent space of the flat base (x = u, y = v, z up). Two framings:
//  - orbitCamera: perspective, looking at a target from direction (theta, phi) at a distance
//    (the windowed viewer's mouse camera, btf-view --view/--distance);
//  - rectifiedCamera: the synthesizer's rectified framing for a view (thesis eq. 3.9,
//    core/projection.h): orthographic along the view direction, so that pixel (col, row)
//    centre of a W x H image is image point x = (col + 0.5) / W, y = 1 - (row + 0.5) / H, the
//    same ray as synth/trace.cpp's sample at the centre of that pixel.
// A Camera is a volume -> clip matrix (OpenGL conventions: NDC in [-1, 1]^3, window row 0 at
// the bottom) and its inverse; the renderers cast one ray per pixel through the inverse.
#pragma once

#include "core/math.h"
#include "core/projection.h"

#include <glm/glm.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <cmath>

namespace btf {

struct Camera {
    glm::mat4 view_proj{1.0f};      // volume -> clip
    glm::mat4 inv_view_proj{1.0f};  // clip -> volume
    glm::vec3 eye{0.0f};            // perspective: the eye point
    bool perspective = false;
    // Rectified framing: a tiled surface is traced unbounded (as the synthesizer does) rather
    // than as a patch of RenderSettings::repeat tiles.
    bool rectified = false;
    // Length in (u, v) units one pixel spans: per unit distance from the eye (perspective) or
    // everywhere (orthographic). Used for the level of detail.
    float pixel_footprint = 0.0f;
    int width = 1, height = 1;
};

struct OrbitView {
    float theta = 0.0f;                  // radians, from the normal; kept below 90 degrees
    float phi = 0.0f;                    // radians
    float distance = 3.0f;               // eye to target, (u, v) units
    glm::vec3 target{0.5f, 0.5f, 0.0f};  // volume point looked at
    float fovy = 45.0f * kPi / 180.0f;   // vertical field of view, radians
};

// Perspective camera at target + distance * sphericalDirection(theta, phi). Screen up is
// -d/dtheta of that direction, which stays defined at theta = 0 (looking straight down from
// phi = 0, screen up is -u: the far side, as if the camera had tilted over from phi = 0).
inline Camera orbitCamera(const OrbitView& o, int width, int height) {
    Camera c;
    c.width = std::max(width, 1);
    c.height = std::max(height, 1);
    c.perspective = true;
    const float theta = std::clamp(o.theta, 0.0f, 89.9f * kPi / 180.0f);
    const float distance = std::max(o.distance, 1e-4f);
    const glm::vec3 dir = sphericalDirection(theta, o.phi);
    const glm::vec3 up(-std::cos(theta) * std::cos(o.phi), -std::cos(theta) * std::sin(o.phi),
                       std::sin(theta));
    c.eye = o.target + distance * dir;
    const glm::mat4 view = glm::lookAt(c.eye, o.target, up);
    // Near and far around the target: the volume is at most a few units across.
    const float near_plane = std::max(1e-3f * distance, 1e-5f);
    const float far_plane = distance + 64.0f;
    const glm::mat4 proj =
        glm::perspective(o.fovy, float(c.width) / float(c.height), near_plane, far_plane);
    c.view_proj = proj * view;
    c.inv_view_proj = glm::mat4(glm::inverse(glm::dmat4(c.view_proj)));
    c.pixel_footprint = 2.0f * std::tan(0.5f * o.fovy) / float(c.height);
    return c;
}

// The synthesizer's rectified framing for view (theta, phi), radians: the image square covers
// [0, 1]^2 of image coordinates (x, y), (core/projection.h's viewProjection for `depth` and
// `tiled`: one period of a tiled surface, the projected volume's box otherwise).
// NDC z runs from h = depth + margin (near) to h = -margin (far) along the view rays.
inline Camera rectifiedCamera(float theta, float phi, float depth, bool tiled, int width,
                              int height) {
    Camera c;
    c.width = std::max(width, 1);
    c.height = std::max(height, 1);
    c.rectified = true;
    const RectifyingProjection p = viewProjection(theta, phi, depth, tiled);
    // Built as clip -> volume, which is affine: a volume point on the ray through (x, y) at
    // height h is p.unproject((x, y), h).
    const double margin = 1e-3 * (1.0 + double(depth));
    const double h_near = double(depth) + margin, h_far = -margin;
    glm::dmat4 m(0.0);  // columns: d/dx_ndc, d/dy_ndc, d/dz_ndc, constant
    // x = (x_ndc + 1) / 2, u = (x - ox) / sx + tx h; likewise y, v; h = h_near + (z_ndc + 1) / 2
    // (h_far - h_near).
    const double dh = 0.5 * (h_far - h_near);
    const double h0 = h_near + dh;  // h at z_ndc = 0
    m[0] = glm::dvec4(0.5 / double(p.sx), 0.0, 0.0, 0.0);
    m[1] = glm::dvec4(0.0, 0.5 / double(p.sy), 0.0, 0.0);
    m[2] = glm::dvec4(double(p.tx) * dh, double(p.ty) * dh, dh, 0.0);
    m[3] = glm::dvec4((0.5 - double(p.ox)) / double(p.sx) + double(p.tx) * h0,
                      (0.5 - double(p.oy)) / double(p.sy) + double(p.ty) * h0, h0, 1.0);
    c.inv_view_proj = glm::mat4(m);
    c.view_proj = glm::mat4(glm::inverse(m));
    // One pixel spans 1 / width of the image, which at normal incidence is the unit square.
    c.pixel_footprint = 1.0f / float(c.width);
    return c;
}

}  // namespace btf
