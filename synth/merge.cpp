#include "synth/merge.h"

#include "core/directions.h"
#include "core/error.h"
#include "synth/raw_io.h"
#include "synth/task.h"

#include <algorithm>
#include <array>
#include <set>

namespace btf {
namespace {

std::string listInts(const std::vector<int>& values) {
    std::string text;
    for (size_t i = 0; i < values.size(); ++i) text += (i ? "," : "") + std::to_string(values[i]);
    return text;
}

// "slice 2/4 (views 2,6,...) is missing" when every part says N, else the missing views.
std::string missingText(const std::vector<int>& missing, const std::set<int>& counts,
                        int views_count) {
    if (counts.size() != 1) return "views " + listInts(missing) + " are in no part";
    const int n = *counts.begin();
    std::string text;
    for (int i = 0; i < n; ++i) {
        const std::vector<int> views = sliceViews({i, n, ""}, views_count);
        if (std::find(missing.begin(), missing.end(), views.front()) == missing.end()) continue;
        text += (text.empty() ? "" : "; ") + std::string("slice ") + std::to_string(i) + "/" +
                std::to_string(n) + " (views " + listInts(views) + ") is missing";
    }
    return text.empty() ? "views " + listInts(missing) + " are in no part" : text;
}

void checkParts(const std::vector<std::filesystem::path>& parts, const std::string& scene_hash,
                int resolution, const DirectionSet& set) {
    if (parts.empty()) throw Error("merge: no parts given");
    std::vector<int> owner(size_t(set.count()), -1);
    std::set<int> counts;
    for (size_t p = 0; p < parts.size(); ++p) {
        const RawPartInfo info = readRawPartHeader(parts[p]);
        const std::string name = "part " + parts[p].string();
        if (info.scene_hash != scene_hash)
            throw Error(name + " was traced from another scene or program (scene hash " +
                        info.scene_hash + ", this scene's is " + scene_hash + ")");
        if (info.resolution != resolution)
            throw Error(name + " has resolution " + std::to_string(info.resolution) +
                        ", the scene asks for " + std::to_string(resolution));
        for (int v : info.views) {
            if (v >= set.count())
                throw Error(name + " holds view " + std::to_string(v) + ", beyond the " +
                            set.name() + " direction set");
            if (owner[size_t(v)] >= 0)
                throw Error(name + " holds view " + std::to_string(v) + ", which part " +
                            parts[size_t(owner[size_t(v)])].string() + " holds too");
            owner[size_t(v)] = int(p);
        }
        counts.insert(info.slices);
    }
    std::vector<int> missing;
    for (int v = 0; v < set.count(); ++v)
        if (owner[size_t(v)] < 0) missing.push_back(v);
    if (!missing.empty()) throw Error("merge: " + missingText(missing, counts, set.count()));
}

}  // namespace

RawBtf mergeRawParts(const std::vector<std::filesystem::path>& parts, const std::string& scene_hash,
                     int resolution, const DirectionSet& set) {
    checkParts(parts, scene_hash, resolution, set);
    RawBtf raw(resolution, set);
    for (const auto& part : parts) readRawPart(part, raw);
    return raw;
}

}  // namespace btf
