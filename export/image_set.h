// Image-set export: every view x light image as one file, named as the measured BTF
// datasets name theirs (the angles in whole degrees, three digits):
//   UTIA     tv%03d_pv%03d/tl%03d_pl%03d_tv%03d_pv%03d.png or .exr, one folder per view, as
//            the UTIA BTF database lays its images out (PNG: sRGB 8-bit; EXR: linear float RGB)
//   UBO2003  tl%03d pl%03d tv%03d pv%03d.jpg (sRGB 8-bit JPEG), as Bonn's UBO2003 and ATRIUM
//            zips name them (the public readers take the angles from the name's last 25
//            characters)
// into a new folder or, for an output ending in .zip, a zip file (files stored, not deflated:
// PNG, JPEG and EXR are compressed already).
#pragma once

#include "export/export_source.h"

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace btf {

enum class ImageSetFormat { Utia, Ubo2003 };
enum class ImageFileType { Png, Exr, Jpeg };

struct ImageSetOptions {
    ImageSetFormat format = ImageSetFormat::Utia;
    ImageFileType type = ImageFileType::Png;  // UBO2003: Jpeg only; UTIA: Png or Exr
    int jpeg_quality = 95;                    // 1..100, chroma not subsampled
};

struct ImageSetResult {
    size_t files = 0;
    uint64_t bytes = 0;  // the folder's files, or the zip file
    double seconds = 0.0;
};

// A direction's angles as a name holds them: whole degrees, rounded to nearest with halves
// away from zero (UBO2014's 23.5 degree ring names 024), phi in [0, 360) (a phi that rounds
// to 360 is 0).
int nameDegreesTheta(const ExportDirection& d);
int nameDegreesPhi(const ExportDirection& d);

// Path of image (view, light) inside the set, relative to its root.
std::string imageSetName(const ImageSetOptions& options, const ExportDirection& view,
                         const ExportDirection& light);

// The 8-bit code a PNG or JPEG stores for linear value v: round(255 srgbEncode(v)), v
// clamped to [0, 1] (core/image.h srgbEncode).
uint8_t srgbCode(float linear);

// Writes the set to `out` (a folder that must not exist yet, or is empty; or NAME.zip) through
// a temporary folder beside it, renamed (or zipped) only when every file is written, so a
// failure or an interrupt leaves nothing. Throws Error with one line: two directions whose
// names round to the same angles, a missing parent folder, an existing non-empty folder,
// a failed write.
ImageSetResult writeImageSet(const ExportSource& source, const ImageSetOptions& options,
                             const std::filesystem::path& out);

}  // namespace btf
