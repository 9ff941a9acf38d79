// What the sweep programs (bench-components, bench-gl_*, bench-synth_sweep) share: flag
// values parsed into one clear error line, JSON written atomically, and a main() that turns
// any error into "bench-NAME: message" and exit status 1. Header only: bench/*.cpp are each
// a program (bench/CMakeLists.txt).
#pragma once

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/limits.h"

#include <tbb/global_control.h>
#include <nlohmann/json.hpp>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

namespace btf::bench {

// The items of a `separator`-separated list, empty items dropped ("a,,b" -> a, b).
inline std::vector<std::string> split(const std::string& text, char separator) {
    std::vector<std::string> items;
    std::stringstream list(text);
    for (std::string item; std::getline(list, item, separator);)
        if (!item.empty()) items.push_back(item);
    return items;
}

// `text` as an integer in [lo, hi]; Error naming `flag` otherwise.
inline int parseCount(const std::string& text, const std::string& flag, int lo, int hi) {
    char* end = nullptr;
    const long n = std::strtol(text.c_str(), &end, 10);
    if (text.empty() || *end != '\0' || n < lo || n > hi)
        throw Error(flag + ": '" + text + "' is not an integer in " +
                    rangeText(Limit{flag.c_str(), lo, hi}));
    return int(n);
}

// `text` as an integer in `limit`'s range (core/limits.h); Error naming `flag` otherwise.
inline int parseCount(const std::string& text, const std::string& flag, const Limit& limit) {
    return parseCount(text, flag, int(limit.min), int(limit.max));
}

// `text` as a finite number; Error naming `flag` otherwise.
inline float parseFloat(const std::string& text, const std::string& flag) {
    char* end = nullptr;
    const float x = std::strtof(text.c_str(), &end);
    if (text.empty() || *end != '\0' || !std::isfinite(x))
        throw Error(flag + ": '" + text + "' is not a number");
    return x;
}

// "Y,CB,CR" component counts, each in kComponents; Error naming `flag` otherwise.
inline std::array<int, 3> parsePreset(const std::string& text, const std::string& flag) {
    const std::vector<std::string> parts = split(text, ',');
    if (parts.size() != 3) throw Error(flag + ": '" + text + "' is not Y,CB,CR");
    return {parseCount(parts[0], flag, kComponents), parseCount(parts[1], flag, kComponents),
            parseCount(parts[2], flag, kComponents)};
}

// `doc` dumped with `indent` to stdout when `path` is empty, else atomically to `path`.
inline void writeJson(const nlohmann::json& doc, const std::string& path, int indent) {
    const std::string text = doc.dump(indent) + "\n";
    if (path.empty()) {
        std::cout << text;
        return;
    }
    writeTextAtomic(path, text);
}

// Runs `run(argc, argv)`; an exception becomes "NAME: message" on stderr and status 1.
template <typename Run>
int guardedMain(const char* name, Run run, int argc, char** argv) {
    try {
        return run(argc, argv);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "%s: %s\n", name, e.what());
        return 1;
    }
}

// --threads N: caps TBB (and so Embree) at N workers while the returned value lives; 0 or
// less leaves every core.
inline std::unique_ptr<tbb::global_control> limitThreads(int threads) {
    if (threads <= 0) return nullptr;
    return std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                 size_t(threads));
}

}  // namespace btf::bench
