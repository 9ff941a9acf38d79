// Reading one level of a JSON document with typed, range-checked values: what the scene
// reader (core/scene.cpp) and its texture slots (core/scene_slots.cpp) share. Internal to core.
#pragma once

#include "core/error.h"
#include "core/limits.h"
#include "core/names.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

namespace btf {

inline std::string joinKey(const std::string& path, const std::string& key) {
    return path.empty() ? key : path + "." + key;
}

inline std::string joinNames(const std::vector<std::string>& names) {
    std::string out;
    for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
    return out;
}

inline std::string formatNumber(double x) {
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%.10g", x);
    return buffer;
}

inline bool allDigits(const std::string& s) {
    return !s.empty() &&
           std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

inline bool isIntegral(const nlohmann::json& v) {
    return v.is_number_integer() ||
           (v.is_number_float() && std::floor(v.get<double>()) == v.get<double>() &&
            std::abs(v.get<double>()) < 9007199254740992.0);
}

// JSON from outside (a scene file, a --set value), refusing nesting deeper than
// kMaxJsonDepth while parsing: the document's recursive walks (dump, comparison) would
// otherwise overflow the stack. Returns a discarded value on a syntax error.
template <typename Input>
nlohmann::json parseJson(Input&& input, const std::string& what) {
    const auto limit_depth = [&](int depth, nlohmann::json::parse_event_t,
                                 nlohmann::json&) -> bool {
        if (depth > kMaxJsonDepth)
            throw Error(what + ": JSON nested deeper than " + std::to_string(kMaxJsonDepth) +
                        " levels");
        return true;
    };
    try {
        return nlohmann::json::parse(std::forward<Input>(input), limit_depth, false);
    } catch (const nlohmann::json::exception&) {
        return nlohmann::json::value_t::discarded;  // a number beyond double's range
    }
}

// Reads one JSON object: refuses keys it does not know up front, then hands out typed
// values (or their defaults) and records each in `out`, the effective scene.
class Reader {
    using json = nlohmann::json;

public:
    Reader(const json* object, std::string path, json& out, std::vector<std::string> known)
        : path_(std::move(path)), out_(out) {
        static const json empty = json::object();
        object_ = object ? object : &empty;
        if (!object_->is_object())
            throw Error(path_ + ": expected an object, got " + object_->dump());
        out_ = json::object();
        for (const auto& item : object_->items()) {
            if (std::find(known.begin(), known.end(), item.key()) == known.end()) {
                throw Error("unknown key '" + joinKey(path_, item.key()) +
                            "' (known: " + joinNames(known) + ")");
            }
        }
    }

    const json* find(const std::string& key) const {
        const auto it = object_->find(key);
        return it == object_->end() ? nullptr : &*it;
    }
    std::string name(const std::string& key) const { return joinKey(path_, key); }
    json& out(const std::string& key) { return out_[key]; }

    bool boolean(const std::string& key, bool fallback) {
        const json* v = find(key);
        if (v && !v->is_boolean())
            throw Error(name(key) + ": expected true or false, got " + v->dump());
        return out_[key] = v ? v->get<bool>() : fallback;
    }

    double number(const std::string& key, double fallback, double lo, double hi) {
        const json* v = find(key);
        if (v && !v->is_number()) throw Error(name(key) + ": expected a number, got " + v->dump());
        const double x = v ? v->get<double>() : fallback;
        checkRange(key, x, lo, hi, v);
        return out_[key] = x;
    }

    int64_t integer(const std::string& key, int64_t fallback, int64_t lo, int64_t hi) {
        const json* v = find(key);
        if (v && !isIntegral(*v))
            throw Error(name(key) + ": expected an integer, got " + v->dump());
        const double x = v ? v->get<double>() : double(fallback);
        checkRange(key, x, double(lo), double(hi), v);  // before the cast, which could overflow
        return out_[key] = int64_t(x);
    }

    int64_t integer(const std::string& key, int64_t fallback, const Limit& limit) {
        return integer(key, fallback, limit.min, limit.max);
    }

    // A value named in core/names.h's table for E.
    template <typename E>
    E choice(const std::string& key, E fallback) {
        const std::string s = text(key, toString(fallback));
        if (const std::optional<E> value = parseName<E>(s)) return *value;
        throw Error(name(key) + ": '" + s + "' is not one of " + nameList<E>());
    }

    std::string text(const std::string& key, const std::string& fallback) {
        const json* v = find(key);
        if (v && !v->is_string()) throw Error(name(key) + ": expected a string, got " + v->dump());
        return out_[key] = v ? v->get<std::string>() : fallback;
    }

private:
    void checkRange(const std::string& key, double x, double lo, double hi, const json* v) const {
        if (x >= lo && x <= hi) return;
        const std::string shown = v ? v->dump() : formatNumber(x);
        if (hi >= 1e300) throw Error(name(key) + ": " + shown + " must be >= " + formatNumber(lo));
        throw Error(name(key) + ": " + shown + " must be in [" + formatNumber(lo) + ", " +
                    formatNumber(hi) + "]");
    }

    const json* object_;
    std::string path_;
    json& out_;
};

}  // namespace btf
