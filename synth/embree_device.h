// One Embree device per process, with an error callback that turns Embree errors into
// btf::Error messages (as Embree's tutorials do with rtcSetDeviceErrorFunction), and the ray
// set-up every query shares.
#pragma once

#include <embree3/rtcore.h>
#include <glm/glm.hpp>

namespace btf {

// The shared device, created on first use. Thread-safe. Throws Error if Embree fails.
RTCDevice embreeDevice();

// Throws Error if the device has recorded an error since the last call, naming `what`.
void checkEmbree(const char* what);

// Fills `ray` for a query of o + t d, t in [tnear, tfar]: every mask bit set, time 0, id 0.
inline void setRay(RTCRay& ray, const glm::vec3& o, const glm::vec3& d, float tnear, float tfar) {
    ray.org_x = o.x;
    ray.org_y = o.y;
    ray.org_z = o.z;
    ray.dir_x = d.x;
    ray.dir_y = d.y;
    ray.dir_z = d.z;
    ray.tnear = tnear;
    ray.tfar = tfar;
    ray.time = 0.0f;
    ray.mask = 0xffffffffu;
    ray.id = 0;
    ray.flags = 0;
}

}  // namespace btf
