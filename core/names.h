// The spelled names of every enumerated setting (core/modes.h), one table per enum: the scene
// file, the package header, the command lines and the JSON reports all print and parse
// through these tables, so a name is written once.
#pragma once

#include "core/modes.h"

#include <cstddef>
#include <iterator>
#include <optional>
#include <string>
#include <string_view>
#include <utility>

namespace btf {

template <typename E>
struct NameEntry {
    E value;
    const char* name;
};

// Names<E>::table lists every value of E with its name, in enum order.
template <typename E>
struct Names;

template <>
struct Names<DiffuseModel> {
    static constexpr NameEntry<DiffuseModel> table[] = {{DiffuseModel::None, "none"},
                                                        {DiffuseModel::Lambert, "lambert"},
                                                        {DiffuseModel::OrenNayar, "oren-nayar"}};
};
template <>
struct Names<SpecularModel> {
    static constexpr NameEntry<SpecularModel> table[] = {
        {SpecularModel::None, "none"},
        {SpecularModel::BlinnPhong, "blinn-phong"},
        {SpecularModel::CookTorrance, "cook-torrance"}};
};
// Impute carries its pass count N as "impute-N": see borderName / parseBorder.
template <>
struct Names<BorderMode> {
    static constexpr NameEntry<BorderMode> table[] = {{BorderMode::None, "none"},
                                                      {BorderMode::Black, "black"},
                                                      {BorderMode::Average, "average"},
                                                      {BorderMode::Impute, "impute"}};
};
template <>
struct Names<MeanMode> {
    static constexpr NameEntry<MeanMode> table[] = {{MeanMode::Direct, "direct"},
                                                    {MeanMode::Fit, "fit"}};
};
template <>
struct Names<PackageStorage> {
    static constexpr NameEntry<PackageStorage> table[] = {{PackageStorage::Float, "float"},
                                                          {PackageStorage::Compact, "compact"}};
};
template <>
struct Names<BaseShape> {
    static constexpr NameEntry<BaseShape> table[] = {
        {BaseShape::Plane, "plane"}, {BaseShape::Torus, "torus"}, {BaseShape::Sphere, "sphere"}};
};
template <>
struct Names<RenderMode> {
    static constexpr NameEntry<RenderMode> table[] = {
        {RenderMode::Relief, "relief"}, {RenderMode::Btf, "btf"}, {RenderMode::Mixed, "mixed"}};
};
template <>
struct Names<Interpolation> {
    static constexpr NameEntry<Interpolation> table[] = {{Interpolation::Nearest, "nearest"},
                                                         {Interpolation::Mean, "mean"},
                                                         {Interpolation::Full, "full"},
                                                         {Interpolation::Fit, "fit"}};
};
template <>
struct Names<WeightFilter> {
    static constexpr NameEntry<WeightFilter> table[] = {{WeightFilter::Nearest, "nearest"},
                                                        {WeightFilter::Linear, "linear"}};
};
template <>
struct Names<TextureFilter> {
    static constexpr NameEntry<TextureFilter> table[] = {{TextureFilter::None, "none"},
                                                         {TextureFilter::Mipmap, "mipmap"}};
};

// The name of `value`; every enumerator is in its table (names_test checks), so "?" means a
// value cast from an out-of-range integer.
template <typename E, typename = decltype(Names<E>::table)>
constexpr const char* toString(E value) {
    for (const auto& entry : Names<E>::table)
        if (entry.value == value) return entry.name;
    return "?";
}

// The value named `name` exactly, or nullopt.
template <typename E>
constexpr std::optional<E> parseName(std::string_view name) {
    for (const auto& entry : Names<E>::table)
        if (name == entry.name) return entry.value;
    return std::nullopt;
}

// "a, b, c" or, with last = " or ", "a, b or c": for error messages listing the choices.
template <typename E>
std::string nameList(const char* last = ", ") {
    std::string out;
    const size_t n = std::size(Names<E>::table);
    for (size_t i = 0; i < n; ++i)
        out += std::string(i == 0 ? "" : i + 1 == n ? last : ", ") + Names<E>::table[i].name;
    return out;
}

// "none, black, average, impute-N" (or with last = " or ", "... average or impute-N"): for
// error messages listing the border modes; impute comes last in the table so its N can follow.
inline std::string borderNameList(const char* last = ", ") {
    constexpr auto& table = Names<BorderMode>::table;
    static_assert(table[std::size(table) - 1].value == BorderMode::Impute);
    return nameList<BorderMode>(last) + "-N";
}

// "none", "black", "average" or "impute-N".
inline std::string borderName(BorderMode mode, int impute_passes) {
    if (mode == BorderMode::Impute) return "impute-" + std::to_string(impute_passes);
    return toString(mode);
}

// "none", "black", "average" or "impute-N" (N decimal digits, at most 9 so it fits an int;
// its range is the caller's to check against kImputePasses) -> (mode, N; 0 unless impute).
inline std::optional<std::pair<BorderMode, int>> parseBorder(std::string_view name) {
    constexpr std::string_view prefix = "impute-";
    if (name.substr(0, prefix.size()) != prefix) {
        const auto mode = parseName<BorderMode>(name);
        if (!mode || *mode == BorderMode::Impute) return std::nullopt;
        return std::pair{*mode, 0};
    }
    const std::string_view digits = name.substr(prefix.size());
    if (digits.empty() || digits.size() > 9) return std::nullopt;
    int n = 0;
    for (const char c : digits) {
        if (c < '0' || c > '9') return std::nullopt;
        n = n * 10 + (c - '0');
    }
    return std::pair{BorderMode::Impute, n};
}

}  // namespace btf
