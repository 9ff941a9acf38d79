// Texture slots of a scene file (height, ambient, diffuse map, specular map): loading a
// {"file"}, {"value"} or {"generator"} slot, converting channels and checking texels (the
// rules are listed at the top of core/scene.cpp). Internal to core.
#pragma once

#include "core/image.h"
#include "core/json_reader.h"
#include "core/scene.h"

#include <filesystem>
#include <string>

namespace btf {

// What a texture slot holds and how its texels are checked.
enum class Slot { Height, Ambient, Diffuse, Specular };

struct SlotContext {
    std::filesystem::path base_dir;
    bool tiled = false;
    const Image* height = nullptr;  // null while loading the height map itself
    DiffuseModel diffuse_model = DiffuseModel::Lambert;
    SpecularModel specular_model = SpecularModel::None;
};

// Loads slot `key` of `parent` (or `fallback` when absent) and records its effective form.
Image readSlot(Reader& parent, const std::string& key, const nlohmann::json& fallback, Slot kind,
               const SlotContext& ctx);

}  // namespace btf
