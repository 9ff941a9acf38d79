#include "synth/embree_device.h"

#include "core/error.h"

#include <mutex>
#include <string>

namespace btf {
namespace {

const char* errorName(RTCError code) {
    switch (code) {
        case RTC_ERROR_NONE:
            return "no error";
        case RTC_ERROR_UNKNOWN:
            return "unknown error";
        case RTC_ERROR_INVALID_ARGUMENT:
            return "invalid argument";
        case RTC_ERROR_INVALID_OPERATION:
            return "invalid operation";
        case RTC_ERROR_OUT_OF_MEMORY:
            return "out of memory";
        case RTC_ERROR_UNSUPPORTED_CPU:
            return "unsupported CPU";
        case RTC_ERROR_CANCELLED:
            return "cancelled";
    }
    return "unrecognised error";
}

// Embree calls this from the thread that hit the error; we keep the first message so
// checkEmbree() can report it on the caller's thread.
thread_local std::string t_last_error;

void onEmbreeError(void*, RTCError code, const char* message) {
    if (t_last_error.empty())
        t_last_error = std::string(errorName(code)) + (message ? std::string(": ") + message : "");
}

}  // namespace

RTCDevice embreeDevice() {
    static std::once_flag once;
    static RTCDevice device = nullptr;
    std::call_once(once, [] {
        device = rtcNewDevice(nullptr);
        if (!device)
            throw Error(std::string("cannot create Embree device: ") +
                        errorName(rtcGetDeviceError(nullptr)));
        rtcSetDeviceErrorFunction(device, onEmbreeError, nullptr);
    });
    return device;
}

void checkEmbree(const char* what) {
    if (t_last_error.empty()) return;
    std::string message = std::string("Embree failed in ") + what + ": " + t_last_error;
    t_last_error.clear();
    throw Error(message);
}

}  // namespace btf
