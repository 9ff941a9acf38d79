// What btf-export exports: every view x light image of a raw BTF as traced (synth/raw_io.h)
// or of a package's full reconstruction at level 0 (core/package.h reconstructImage), in
// the raw BTF's memory layout, with the direction set they were made on.
#pragma once

#include "synth/raw_btf.h"

#include <filesystem>
#include <string>
#include <vector>

namespace btf {

enum class ExportInput { Raw, Package };

// One direction of the set, radians, tangent space (README, "Conventions").
struct ExportDirection {
    float theta;
    float phi;  // in [0, 2 pi)
};

struct ExportSource {
    ExportInput input = ExportInput::Raw;
    RawBtf btf;  // linear RGB; for a package the reconstruction, its mask all covered
    std::vector<ExportDirection> directions;  // btf.directions: views and lights, index order
    std::string scene_json;                   // the effective scene, for people

    int resolution() const { return btf.resolution; }
    int directionCount() const { return int(directions.size()); }
};

// Reads PATH, a raw BTF (btf:format "raw-btf") or a package (btf:format_version), and
// reconstructs a package's images in parallel with a progress line. Throws Error with one
// line naming the file when it is neither, or unreadable.
ExportSource loadExportSource(const std::filesystem::path& path);

}  // namespace btf
