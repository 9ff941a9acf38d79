// Writing a package (core/package.h): one multi-part OpenEXR file, written atomically with
// OpenEXR's own library. OpenImageIO reads it (core/package_io.cpp) and other tools may; the
// writer stays off OpenImageIO because its Debian build loads 261 shared libraries (116 MiB,
// 0.4 s), and the package is all a default btf-synth run writes (synth/file_io.h).
//
// The file is what OpenImageIO's EXR writer made of the same parts (README, "Package file"):
// scan lines, ZIP compression, channels R, G, B, A (as many as the part has), every part's
// data window at the origin inside one display window (the union), the part's name in
// "name", its encoding in btf:encoding, the package header's btf:* attributes on part 0, as
// strings, ints and floats. Unlike OpenImageIO's, no DateTime: the same package gives the
// same bytes.
#include "core/package_internal.h"

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/exr_header_check.h"
#include "core/names.h"
#include "core/package_storage.h"

#include <Imath/half.h>
#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFloatAttribute.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfIntAttribute.h>
#include <OpenEXR/ImfMultiPartOutputFile.h>
#include <OpenEXR/ImfOutputPart.h>
#include <OpenEXR/ImfPartType.h>
#include <OpenEXR/ImfStringAttribute.h>
#include <OpenEXR/ImfThreading.h>
#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <exception>
#include <mutex>
#include <thread>

namespace btf {

PartEncoding partEncoding(const PackageInfo& info, const std::string& name) {
    if (info.storage == PackageStorage::Float) return PartEncoding::Float;
    if (name == "eigen" || name == "weight") return PartEncoding::Half;
    if (name == "relief") return PartEncoding::Unorm16;
    if (name == "ambient") return info.colour_encoding[0];
    if (name == "diffuse") return info.colour_encoding[1];
    if (name == "specular") return info.colour_encoding[2];
    return PartEncoding::Float;
}

bool storedInFile(const PackageInfo& info, const std::string& name) {
    return info.storage == PackageStorage::Float || (name != "index" && name != "index_weight");
}

StoredPixel storedPixel(PartEncoding encoding) {
    switch (encoding) {
        case PartEncoding::Half:
        case PartEncoding::Srgb8:  // codes 0..255 are exact halves
        case PartEncoding::Unorm8:
            return StoredPixel::Half;
        case PartEncoding::Unorm16:
            return StoredPixel::Uint;
        default:
            return StoredPixel::Float;
    }
}

namespace {

// A part as the file stores it: its encoding, channels and the values in the writer's type
// (float, or the integer codes of srgb8 / unorm16, core/package_storage.h).
struct StoredPart {
    std::string name;
    PartEncoding encoding = PartEncoding::Float;
    int width = 0, height = 0, channels = 0;
    std::vector<float> floats;    // float, half, srgb8 (codes as floats)
    std::vector<uint32_t> codes;  // unorm16
};

[[noreturn]] void notExact(const std::string& where, const std::string& name, float value,
                           PartEncoding encoding) {
    throw Error(where + ": part '" + name + "' holds " + std::to_string(value) + ", which " +
                encodingName(encoding) +
                " storage does not keep exactly (core/package_storage.h rounds before packing)");
}

// The stored form of one part; every value must be one the encoding keeps exactly, so the
// round trip is lossless. A compact relief map keeps height and cone ratio (slopes derived).
StoredPart encodePart(const std::string& name, const Image& image, PartEncoding encoding,
                      const std::string& where) {
    StoredPart part{name, encoding, image.width, image.height, image.channels, {}, {}};
    const bool relief = encoding == PartEncoding::Unorm16 && name == "relief";
    if (relief) part.channels = 2;
    const size_t count = image.texelCount() * size_t(part.channels);
    if (encoding == PartEncoding::Unorm16)
        part.codes.resize(count);
    else
        part.floats.resize(count);
    const auto value = [&](size_t i) {
        return image
            .data[i / size_t(part.channels) * size_t(image.channels) + i % size_t(part.channels)];
    };
    // Stores value i; false where the encoding does not keep it exactly.
    const auto store = [&](size_t i) {
        const float v = value(i);
        switch (encoding) {
            case PartEncoding::Float:
                part.floats[i] = v;
                return true;
            case PartEncoding::Half:
                part.floats[i] = v;
                return std::abs(v) <= kHalfMax && roundToHalf(v) == v;
            case PartEncoding::Srgb8:
            case PartEncoding::Unorm8: {
                const bool linear = encoding == PartEncoding::Unorm8 ||
                                    (image.channels == 4 && i % size_t(part.channels) == 3);
                const int code = linear ? int(unorm8Code(v)) : int(srgb8Code(v));
                part.floats[i] = float(code);
                return (linear ? unorm8Value(code) : srgb8Value(code)) == v;
            }
            case PartEncoding::Unorm16: {
                const uint16_t code = unorm16Code(v);
                part.codes[i] = code;
                return unorm16Value(code) == v;
            }
        }
        return false;
    };
    // In parallel (a serial pass over stones' parts took tens of ms); the error names the
    // first value not kept, as a serial pass would.
    std::atomic<size_t> first_bad{count};
    tbb::parallel_for(tbb::blocked_range<size_t>(0, count, size_t(1) << 15),
                      [&](const tbb::blocked_range<size_t>& range) {
                          for (size_t i = range.begin(); i != range.end(); ++i)
                              if (!store(i)) {
                                  size_t seen = first_bad.load();
                                  while (i < seen && !first_bad.compare_exchange_weak(seen, i)) {
                                  }
                                  break;
                              }
                      });
    if (first_bad.load() < count) notExact(where, name, value(first_bad.load()), encoding);
    return part;
}

std::vector<StoredPart> storedParts(const Package& package, const std::string& where) {
    Image fit_image;
    if (package.mean_fit) fit_image = meanFitImage(*package.mean_fit);
    std::vector<StoredPart> parts;
    for (const auto& [name, image] : partsOf(package, &fit_image))
        if (storedInFile(package.info, name))
            parts.push_back(encodePart(name, *image, partEncoding(package.info, name), where));
    return parts;
}

// The header attributes of core/package.h's PackageInfo, on part 0.
void writeHeader(Imf::Header& head, const PackageInfo& info) {
    const auto text = [&](const char* name, const std::string& value) {
        head.insert(name, Imf::StringAttribute(value));
    };
    const auto integer = [&](const char* name, int value) {
        head.insert(name, Imf::IntAttribute(value));
    };
    const auto real = [&](const char* name, float value) {
        head.insert(name, Imf::FloatAttribute(value));
    };
    integer("btf:format_version", kPackageFormatVersion);
    text("btf:storage", toString(info.storage));
    text("btf:directions", info.direction_set);
    text("btf:color", info.color_space);
    integer("btf:resolution", info.resolution);
    integer("btf:levels", info.levels());
    text("btf:level_sizes", joinInts(info.level_sizes.data(), info.level_sizes.size()));
    text("btf:components", joinInts(info.components.data(), 3));
    text("btf:requested_components", joinInts(info.requested_components.data(), 3));
    std::string level_components;
    for (size_t k = 0; k < info.level_components.size(); ++k) {
        if (k) level_components += ';';
        level_components += joinInts(info.level_components[k].data(), 3);
    }
    text("btf:level_components", level_components);
    text("btf:border", borderName(info.border, info.impute_passes));
    text("btf:mean", toString(info.mean));
    text("btf:scene", info.scene_json);
    text("btf:seed", std::to_string(info.seed));
    real("btf:depth", info.depth);
    integer("btf:tiled", int(info.tiled));
    if (!info.surface) text("btf:surface", "none");
    integer("btf:shadows", int(info.shadows));
    real("btf:light_intensity", info.light_intensity);
    text("btf:diffuse_model", toString(info.diffuse_model));
    text("btf:specular_model", toString(info.specular_model));
    text("btf:base_shape", toString(info.base_shape));
    text("btf:base_params", info.base_params);
    if (!info.content_hash.empty()) text("btf:content_hash", info.content_hash);
}

Imf::PixelType pixelType(PartEncoding encoding) {
    switch (storedPixel(encoding)) {
        case StoredPixel::Half:
            return Imf::HALF;
        case StoredPixel::Uint:
            return Imf::UINT;
        default:
            return Imf::FLOAT;
    }
}

constexpr const char* kChannelNames[] = {"R", "G", "B", "A"};

// One header per part; they share one display window, the union of the data windows.
std::vector<Imf::Header> partHeaders(const std::vector<StoredPart>& parts) {
    int full_w = 1, full_h = 1;
    for (const StoredPart& part : parts) {
        full_w = std::max(full_w, part.width);
        full_h = std::max(full_h, part.height);
    }
    const Imath::Box2i display(Imath::V2i(0, 0), Imath::V2i(full_w - 1, full_h - 1));
    std::vector<Imf::Header> headers;
    for (const StoredPart& part : parts) {
        const Imath::Box2i data(Imath::V2i(0, 0), Imath::V2i(part.width - 1, part.height - 1));
        // Lossless, so the round trip is bit-exact.
        Imf::Header head(display, data, 1.0f, Imath::V2f(0.0f, 0.0f), 1.0f, Imf::INCREASING_Y,
                         Imf::ZIP_COMPRESSION);
        for (int c = 0; c < part.channels; ++c)
            head.channels().insert(kChannelNames[c], Imf::Channel(pixelType(part.encoding)));
        head.setName(part.name);
        head.setType(Imf::SCANLINEIMAGE);
        head.insert("btf:encoding", Imf::StringAttribute(encodingName(part.encoding)));
        headers.push_back(head);
    }
    return headers;
}

// The part's values as the frame buffer of its channels, in the channels' own type: OpenEXR
// converts pixel types on reading only. Half parts are converted here (`halves` holds them;
// every value is exact in its encoding, so the conversion is too).
Imf::FrameBuffer frameBuffer(const StoredPart& part, std::vector<Imath::half>& halves) {
    const Imf::PixelType type = pixelType(part.encoding);
    const char* base = nullptr;
    size_t value = 0;
    if (type == Imf::UINT) {
        base = reinterpret_cast<const char*>(part.codes.data());
        value = sizeof(uint32_t);
    } else if (type == Imf::HALF) {
        halves.assign(part.floats.begin(), part.floats.end());
        base = reinterpret_cast<const char*>(halves.data());
        value = sizeof(Imath::half);
    } else {
        base = reinterpret_cast<const char*>(part.floats.data());
        value = sizeof(float);
    }
    const size_t pixel = value * size_t(part.channels);
    Imf::FrameBuffer buffer;
    for (int c = 0; c < part.channels; ++c)
        buffer.insert(kChannelNames[c],
                      Imf::Slice(type, const_cast<char*>(base) + value * size_t(c), pixel,
                                 pixel * size_t(part.width)));
    return buffer;
}

// Threads for the parts' ZIP blocks: the caller's share of the machine (its task arena,
// capped by --threads), 0 (the calling thread alone) for one. A block's bytes and their order
// do not depend on it. OpenEXR's pool, shared by every writer in the process (batch jobs
// write side by side), is sized once to the machine.
int compressionThreads() {
    static std::once_flag pool;
    std::call_once(pool, [] {
        Imf::setGlobalThreadCount(int(std::max(1u, std::thread::hardware_concurrency())));
    });
    const int threads = std::min(
        tbb::this_task_arena::max_concurrency(),
        int(tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism)));
    return threads > 1 ? threads : 0;
}

}  // namespace

void writePackage(const std::filesystem::path& path, const Package& package) {
    const std::string where = "package " + path.string();
    validatePackage(package, where);
    const std::vector<StoredPart> parts = storedParts(package, where);
    std::vector<Imf::Header> headers = partHeaders(parts);
    writeHeader(headers.front(), package.info);

    AtomicFile file(path);
    try {
        Imf::MultiPartOutputFile out(file.tempPath().c_str(), headers.data(), int(headers.size()),
                                     false, compressionThreads());
        std::vector<Imath::half> halves;
        for (size_t i = 0; i < parts.size(); ++i) {
            Imf::OutputPart part(out, int(i));
            part.setFrameBuffer(frameBuffer(parts[i], halves));
            part.writePixels(parts[i].height);
        }
    } catch (const std::exception& e) {  // Iex::BaseExc: a failed write, a full disk
        std::string message = e.what();
        std::replace(message.begin(), message.end(), '\n', ' ');
        throw Error(where + ": cannot write: " + message);
    }
    checkExrWritten(file.tempPath(), where);
    file.commit();
}

}  // namespace btf
