// Package files compared as the batch tests need: every part's pixels byte for byte and every
// header attribute, except DateTime, which OpenImageIO stamps with the time of writing.
#pragma once

#include <OpenImageIO/imageio.h>

#include <filesystem>
#include <string>
#include <vector>

namespace btf::test {

// "" when `a` and `b` hold the same parts, pixels and attributes; else what differs.
inline std::string packageDifference(const std::filesystem::path& a,
                                     const std::filesystem::path& b) {
    auto in_a = OIIO::ImageInput::open(a.string());
    auto in_b = OIIO::ImageInput::open(b.string());
    if (!in_a || !in_b) return "cannot open " + (in_a ? b : a).string();
    for (int s = 0;; ++s) {
        const bool has_a = in_a->seek_subimage(s, 0), has_b = in_b->seek_subimage(s, 0);
        if (has_a != has_b) return "part count differs at part " + std::to_string(s);
        if (!has_a) return "";
        const OIIO::ImageSpec &sa = in_a->spec(), &sb = in_b->spec();
        const std::string part = "part " + std::to_string(s) + " (" +
                                 std::string(sa.get_string_attribute("oiio:subimagename")) + ")";
        if (sa.width != sb.width || sa.height != sb.height || sa.nchannels != sb.nchannels ||
            sa.format != sb.format)
            return part + ": size, channels or type differ";
        std::vector<std::string> attributes_a, attributes_b;
        for (const auto& p : sa.extra_attribs)
            if (p.name() != "DateTime")
                attributes_a.push_back(p.name().string() + "=" + std::string(sa.metadata_val(p)));
        for (const auto& p : sb.extra_attribs)
            if (p.name() != "DateTime")
                attributes_b.push_back(p.name().string() + "=" + std::string(sb.metadata_val(p)));
        if (attributes_a != attributes_b) return part + ": header attributes differ";
        const size_t bytes = sa.image_bytes(true);
        std::vector<unsigned char> pa(bytes), pb(bytes);
        if (!in_a->read_image(s, 0, 0, sa.nchannels, sa.format, pa.data()) ||
            !in_b->read_image(s, 0, 0, sb.nchannels, sb.format, pb.data()))
            return part + ": cannot read the pixels";
        if (pa != pb) return part + ": pixels differ";
    }
}

// The raw parts (*.exr) in a batch's parts folder; their .stats.json do not count.
inline int rawParts(const std::filesystem::path& dir) {
    int parts = 0;
    for (const auto& entry : std::filesystem::directory_iterator(dir))
        parts += entry.path().extension() == ".exr";
    return parts;
}

}  // namespace btf::test
