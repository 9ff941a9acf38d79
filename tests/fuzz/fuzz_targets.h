// The fuzz targets' bodies (README, "Hardening"): each feeds one input to a reader the way a
// command would and lets only btf::Error through, so anything else (another exception, a
// sanitizer report, an allocation libFuzzer's -malloc_limit_mb refuses) is a finding. Shared
// by the libFuzzer programs (tests/fuzz/fuzz_*.cpp, scripts/fuzz.sh) and the unit test that
// replays every kept crasher (tests/synth/corrupt_inputs_test.cpp).
#pragma once

#include "core/environment.h"
#include "core/error.h"
#include "core/image.h"
#include "core/package.h"
#include "core/scene.h"
#include "export/bonn_read.h"
#include "synth/import_names.h"
#include "synth/raw_io.h"

#include <unistd.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace btf::fuzz {

namespace fs = std::filesystem;

// A private folder (in memory under /dev/shm when there is one) holding the input file and a
// small texture, t.png, that fuzzed scenes can name as a file slot.
inline const fs::path& workDir() {
    static const fs::path dir = [] {
        std::error_code ec;
        const fs::path base =
            fs::is_directory("/dev/shm", ec) ? fs::path("/dev/shm") : fs::temp_directory_path();
        const fs::path d = base / ("btf-fuzz-" + std::to_string(getpid()));
        fs::create_directories(d);
        Image texture(4, 4, 3, 0.5f);
        writeImage(d / "t.png", texture);
        return d;
    }();
    return dir;
}

inline fs::path writeInput(const uint8_t* data, size_t size, const std::string& name) {
    const fs::path path = workDir() / name;
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), std::streamsize(size));
    return path;
}

// Whether any "size" in the document (a generator's or the sky's) asks for more than 128
// texels a side: legal up to core/limits.h, but seconds per input, which would starve the
// fuzzer; the limits themselves are tested at their edges in tests/core/limits_test.cpp.
inline bool costly(const nlohmann::json& doc) {
    if (doc.is_object()) {
        for (const auto& [key, value] : doc.items()) {
            if (key == "size") {
                if (value.is_number() && value.get<double>() > 128) return true;
                if (value.is_array())
                    for (const auto& x : value)
                        if (!x.is_number() || x.get<double>() > 128) return true;
            }
            if (costly(value)) return true;
        }
    } else if (doc.is_array()) {
        for (const auto& x : doc)
            if (costly(x)) return true;
    }
    return false;
}

// The scene reader with --set overrides: the input is the scene file's text, then up to 8
// overrides, each after a NUL byte. A scene that loads must load again, identically, from its
// effective JSON (README, "Scenes").
inline void scene(const uint8_t* data, size_t size) {
    std::vector<std::string> pieces(1);
    for (size_t i = 0; i < size; ++i) {
        if (data[i] == 0) {
            if (pieces.size() == 9) break;
            pieces.emplace_back();
        } else {
            pieces.back() += char(data[i]);
        }
    }
    const std::vector<std::string> overrides(pieces.begin() + 1, pieces.end());
    nlohmann::json doc = nlohmann::json::parse(pieces[0], nullptr, false);
    if (!doc.is_discarded()) {
        try {
            for (const auto& o : overrides) applyOverride(doc, o);
        } catch (const Error&) {
        }
        if (costly(doc)) return;
    }
    const fs::path file = writeInput(reinterpret_cast<const uint8_t*>(pieces[0].data()),
                                     pieces[0].size(), "scene.json");
    Scene loaded;
    try {
        loaded = loadScene(file, overrides);
    } catch (const Error&) {
        return;
    }
    const Scene again = sceneFromJson(loaded.json, workDir());
    if (again.json != loaded.json)
        throw std::logic_error("the effective scene JSON does not load back to itself");
}

// The package reader, surface parts only and whole.
inline void package(const uint8_t* data, size_t size) {
    const fs::path file = writeInput(data, size, "in.btf.exr");
    try {
        readPackage(file, PackageParts::Surface);
    } catch (const Error&) {
    }
    try {
        readPackage(file);
    } catch (const Error&) {
    }
}

// The whole raw BTF reader (btf-synth --from-raw).
inline void raw(const uint8_t* data, size_t size) {
    const fs::path file = writeInput(data, size, "raw.exr");
    try {
        RawBtfInfo info;
        readRawBtf(file, &info);
    } catch (const Error&) {
    }
}

// The partial raw BTF readers (btf-synth merge, batch's resume check).
inline void rawPart(const uint8_t* data, size_t size) {
    const fs::path file = writeInput(data, size, "part.exr");
    try {
        readRawPartHeader(file);
    } catch (const Error&) {
    }
    try {
        RawBtf raw;
        RawPartInfo info;
        readRawPart(file, raw, &info);
    } catch (const Error&) {
    }
}

// The image-set name parser (btf-synth --from-images): a name it accepts must be exactly the
// documented pattern, three digits per angle within range, and parse back to itself.
inline void imageName(const uint8_t* data, size_t size) {
    const std::string_view input(reinterpret_cast<const char*>(data), size);
    const auto name = parseImageSetName(input);
    if (!name) return;
    const char sep = name->naming == ImageSetNaming::Ubo2003 ? ' ' : '_';
    char front[32];
    std::snprintf(front, sizeof(front), "tl%03d%cpl%03d%ctv%03d%cpv%03d.", name->light_theta, sep,
                  name->light_phi, sep, name->view_theta, sep, name->view_phi);
    std::string extension(input.substr(std::min(input.size(), std::string_view(front).size())));
    for (char& c : extension) c = char(std::tolower(static_cast<unsigned char>(c)));
    if (input.substr(0, std::string_view(front).size()) != front || extension != name->extension)
        throw std::logic_error("an accepted image-set name is not the pattern it parsed to");
    if (name->light_theta > 90 || name->view_theta > 90 || name->light_phi > 359 ||
        name->view_phi > 359)
        throw std::logic_error("an accepted image-set name has an angle out of range");
}

// The Bonn .btf reader (btf-export's own DFMF reader): what it accepts must have matrices of
// the sizes its header declares, and write and read back to the same bytes.
inline void bonn(const uint8_t* data, size_t size) {
    BonnBtf btf;
    try {
        btf = parseBonnBtf(data, size, "in.btf");
    } catch (const Error&) {
        return;
    }
    for (const BonnChannel& c : btf.channels) {
        const size_t k = size_t(c.components);
        if (k < 1 || c.singular.size() != k || c.u.size() != btf.rows() * k ||
            c.sxv.size() != btf.columns() * k)
            throw std::logic_error("an accepted Bonn BTF has matrices of the wrong size");
    }
    const std::string bytes = serializeBonnBtf(btf);
    const BonnBtf again =
        parseBonnBtf(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size(), "again.btf");
    if (serializeBonnBtf(again) != bytes)
        throw std::logic_error("an accepted Bonn BTF does not write and read back to itself");
}

// Whether every component of v is finite and >= 0.
inline bool finiteLight(const glm::vec3& v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z) && v.x >= 0.0f &&
           v.y >= 0.0f && v.z >= 0.0f;
}

// The environment-map reader (light.environment {"file": ...}, any format OpenImageIO reads):
// a map it accepts must give finite light >= 0 wherever the renderer and the synthesizer use
// it: irradiance, the per-direction weights, sampled directions and their densities.
inline void environment(const uint8_t* data, size_t size) {
    const fs::path file = writeInput(data, size, "env.exr");
    std::optional<Environment> env;
    try {
        env = makeEnvironment({{"file", file.string()}}, workDir(), 0.25f);
    } catch (const Error&) {
        return;
    }
    if (!finiteLight(env->horizontalIrradiance()))
        throw std::logic_error("an accepted environment map has non-finite irradiance");
    for (const glm::vec3& e : directionIrradiance(*env))
        if (!finiteLight(e))
            throw std::logic_error("an accepted environment map has a non-finite direction weight");
    for (int i = 0; i < 16; ++i) {
        glm::vec3 w(0.0f);
        const float pdf =
            env->sample(glm::vec2((float(i % 4) + 0.5f) / 4.0f, float(i / 4) / 4.0f), &w);
        if (!(std::isfinite(pdf) && pdf >= 0.0f))
            throw std::logic_error("an accepted environment map samples a non-finite density");
        if (pdf == 0.0f) continue;
        // |w| = 1 up to float trigonometry, far inside 1e-3
        if (!(std::abs(glm::length(w) - 1.0f) < 1e-3f && w.z >= 0.0f) ||
            !finiteLight(env->radiance(w)) || !std::isfinite(env->pdf(w)))
            throw std::logic_error("an accepted environment map samples a bad direction");
    }
}

}  // namespace btf::fuzz
