// A structural check of an OpenEXR file's headers against its size, made before OpenEXR
// reads them: OpenEXR allocates what an attribute's size field or a part's chunk count
// claims before finding the file too short, so a forged header of a few bytes could ask for
// gigabytes. Files that do not start with the OpenEXR magic number are left alone.
#pragma once

#include <filesystem>
#include <string>

namespace btf {

// Throws Error("WHERE: ...") when an attribute's size runs past the end of the file, a
// header does not end, or a part's data window, tiles or chunk count need an offset table
// larger than the file. Reads at most the headers (stops at the first offset table).
void checkExrHeaders(const std::filesystem::path& path, const std::string& where);

}  // namespace btf
