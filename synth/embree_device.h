// One Embree device per process, with an error callback that turns Embree errors into
// btf::Error messages (as Embree's tutorials do with rtcSetDeviceErrorFunction).
#pragma once

#include <embree3/rtcore.h>

namespace btf {

// The shared device, created on first use. Thread-safe. Throws Error if Embree fails.
RTCDevice embreeDevice();

// Throws Error if the device has recorded an error since the last call, naming `what`.
void checkEmbree(const char* what);

}  // namespace btf
