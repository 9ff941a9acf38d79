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

// After writing: throws Error("WHERE: ...") unless the file at `path` holds every chunk its
// offset tables point to (OpenEXR through OpenImageIO lets a failed write pass silently, so a
// full disk or a file-size limit would otherwise leave a short file that looks written). A
// PNG must end with its IEND chunk. Other formats pass unchecked.
void checkExrWritten(const std::filesystem::path& path, const std::string& where);

}  // namespace btf
