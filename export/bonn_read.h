// Our own reader of Bonn's DFMF file (export/bonn_btf.h has the layout): a pure function of
// the bytes, so a fuzzer can feed it anything. Every count is checked against the bytes
// that are left before anything is allocated for it.
#pragma once

#include "export/bonn_btf.h"

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>

namespace btf {

// Limits on what a file may declare (more is a corrupt header, not a BTF): directions per
// list, image side, channels, the length of a name or the XML text, rotations.
inline constexpr uint32_t kBonnMaxDirections = 100000;
inline constexpr uint32_t kBonnMaxSide = 1u << 16;
inline constexpr uint32_t kBonnMaxChannels = 64;
inline constexpr uint32_t kBonnMaxText = 1u << 26;

// Parses a whole file held in memory. `where` names it in errors. Accepts header versions 1
// to 4, the signature with or without "R", scalar sizes 2, 4 and 8 (values are returned as
// float) and any colour model (bonnValue is then the decorrelated channel). Throws Error
// "WHERE: ..." with one line on anything else: a wrong signature, a meta-data size that
// disagrees with what it holds, light lists that differ between views, a matrix whose rows
// or columns are not V L and W H, a non-finite value, bytes missing or left over.
BonnBtf parseBonnBtf(const uint8_t* data, size_t size, const std::string& where);

// Reads `path` and parses it. Throws Error naming the file.
BonnBtf readBonnBtf(const std::filesystem::path& path);

}  // namespace btf
