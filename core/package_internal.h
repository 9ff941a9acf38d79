// What the package's layout, validation, EXR reader and writer and reconstruction files
// share. Internal to core; core/package.h is the contract.
#pragma once

#include "core/directions.h"
#include "core/package.h"

#include <string>
#include <utility>
#include <vector>

namespace btf {

inline constexpr int kViews = kDirectionCount;

// Every part in file order with the member a Package keeps it in. mean_fit (no image member:
// Package::mean_fit, stored as meanFitImage) is present only with btf:mean = fit.
struct PartEntry {
    const char* name;
    Image Package::*image;
};
inline constexpr PartEntry kParts[] = {{"eigen", &Package::eigen},
                                       {"weight", &Package::weight},
                                       {"mean", &Package::mean},
                                       {"mean_fit", nullptr},
                                       {"index", &Package::index},
                                       {"index_weight", &Package::index_weight},
                                       {"projection", &Package::projection},
                                       {"relief", &Package::relief},
                                       {"ambient", &Package::ambient},
                                       {"diffuse", &Package::diffuse},
                                       {"specular", &Package::specular}};

std::string joinInts(const int* values, size_t count, char sep = ',');

// Strict "a,b,c" of non-negative integers; throws with `what` on anything else.
std::vector<int> parseInts(const std::string& text, const std::string& what);

// The parts in file order; `fit_image` stands for mean_fit (built by the caller), which is
// listed only when the package has a fitted mean.
std::vector<std::pair<std::string, const Image*>> partsOf(const Package& p, const Image* fit_image);

MeanFit meanFitFromImage(const Image& image);

// How the package's storage keeps part `name` (README, "Package file").
PartEncoding partEncoding(const PackageInfo& info, const std::string& name);

// Compact packages compute their index maps (compactIndexMaps) instead of storing them.
bool storedInFile(const PackageInfo& info, const std::string& name);

// The pixel type a part of `encoding` is stored in: half for half, srgb8 and unorm8 (codes
// 0..255 are exact halves), 32-bit unsigned for unorm16's codes, float for float.
enum class StoredPixel { Half, Uint, Float };
StoredPixel storedPixel(PartEncoding encoding);

// Throws unless `version` is one this build reads (kOldestPackageFormatVersion..
// kPackageFormatVersion). readPackage checks it first, before reading
// attributes laid out by that version; validatePackage again, since writePackage validates
// in-memory packages with it.
void checkFormatVersion(int version, const std::string& where);

}  // namespace btf
