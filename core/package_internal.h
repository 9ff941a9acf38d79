// What the package's layout, validation, EXR I/O and reconstruction files share. Internal to
// core; core/package.h is the contract.
#pragma once

#include "core/directions.h"
#include "core/package.h"

#include <string>
#include <utility>
#include <vector>

namespace btf {

inline constexpr int kViews = kDirectionCount;

// Part names in file order; mean_fit only with btf:mean = fit.
inline constexpr const char* kPartNames[] = {"eigen",   "weight",       "mean",       "mean_fit",
                                             "index",   "index_weight", "projection", "relief",
                                             "ambient", "diffuse",      "specular"};

std::string joinInts(const int* values, size_t count, char sep = ',');

// Strict "a,b,c" of non-negative integers; throws with `what` on anything else.
std::vector<int> parseInts(const std::string& text, const std::string& what);

// The parts in file order; `fit_image` stands for mean_fit (built by the caller), which is
// listed only when the package has a fitted mean.
std::vector<std::pair<std::string, const Image*>> partsOf(const Package& p, const Image* fit_image);

MeanFit meanFitFromImage(const Image& image);

}  // namespace btf
