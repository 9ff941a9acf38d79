// A zip file of files from a folder (libzip), written atomically (core/atomic_file.h), and
// what one holds.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace btf {

// Stores root / name for each of `names` (relative paths, '/'-separated) into `zip` under that
// name, uncompressed. Throws Error naming the zip file on failure; the target is then as it
// was.
void writeZip(const std::filesystem::path& zip, const std::filesystem::path& root,
              const std::vector<std::string>& names);

// The entry names of `zip`, in its order, and one entry's bytes. Throw Error naming the file.
std::vector<std::string> zipEntryNames(const std::filesystem::path& zip);
std::string zipEntry(const std::filesystem::path& zip, const std::string& name);

}  // namespace btf
