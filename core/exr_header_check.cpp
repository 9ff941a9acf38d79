#include "core/exr_header_check.h"

#include "core/error.h"
#include "core/limits.h"

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <vector>

namespace btf {
namespace {

constexpr uint32_t kMagic = 20000630;  // 0x762f3101, little-endian on disk
constexpr uint32_t kTiledFlag = 0x200, kMultiPartFlag = 0x1000;

// The headers must lie within the first 16 MiB (a package's are a few kilobytes).
constexpr size_t kMaxHeaderBytes = size_t(16) << 20;

struct Cursor {
    const std::vector<char>& bytes;  // the file's first kMaxHeaderBytes at most
    uint64_t file_size = 0;
    size_t at = 0;
    const std::string& where;

    [[noreturn]] void fail(const std::string& what) const {
        throw Error(where + ": not a valid OpenEXR file (" + what + ")");
    }
    int32_t int32() {
        if (bytes.size() - at < 4) fail("the headers run past the end of the file");
        int32_t v;
        std::memcpy(&v, &bytes[at], 4);  // OpenEXR is little-endian, as is every target here
        at += 4;
        return v;
    }
    std::string name() {
        const size_t end = at;
        size_t n = 0;
        while (end + n < bytes.size() && bytes[end + n] != 0 && n < 256) ++n;
        if (end + n >= bytes.size() || n == 256) fail("an attribute name does not end");
        at = end + n + 1;
        std::string text(&bytes[end], n);
        for (char& ch : text)  // an error is one printable line
            if (ch < 32 || ch > 126) ch = '?';
        return text;
    }
};

// Lines per chunk of a scanline part by its compression (OpenEXR's table): at least 1.
int64_t linesPerChunk(uint8_t compression) {
    switch (compression) {
        case 3:  // ZIP
        case 5:  // PXR24
            return 16;
        case 4:  // PIZ
        case 6:  // B44
        case 7:  // B44A
        case 8:  // DWAA
            return 32;
        case 9:  // DWAB
            return 256;
        default:
            return 1;
    }
}

// Bytes per pixel of a chlist value: per channel a name, then int32 type (0 uint, 1 half,
// 2 float), pLinear, 3 reserved bytes and two int32 samplings.
int64_t pixelBytes(const char* value, size_t size) {
    int64_t bytes = 0;
    for (size_t at = 0; at < size && value[at] != 0;) {
        while (at < size && value[at] != 0) ++at;  // the name
        if (size - at < 17) return -1;
        int32_t type;
        std::memcpy(&type, value + at + 1, 4);
        bytes += type == 1 ? 2 : 4;
        at += 17;
    }
    return bytes;
}

// The bytes OpenEXR reads for an attribute value of `type`, -1 where they run past `size`.
// OpenEXR reads the types it knows by their own encoding, whatever the size field says, so a
// size that disagrees moves every later attribute onto other bytes (a garbage size there
// then asks for gigabytes); the other types it reads by the size field.
int64_t valueBytes(const std::string& type, const char* value, size_t size) {
    static const std::pair<const char*, int64_t> fixed[] = {
        {"box2i", 16},      {"box2f", 16},   {"chromaticities", 32},
        {"compression", 1}, {"double", 8},   {"envmap", 1},
        {"float", 4},       {"int", 4},      {"keycode", 28},
        {"lineOrder", 1},   {"m33f", 36},    {"m33d", 72},
        {"m44f", 64},       {"m44d", 128},   {"rational", 8},
        {"tiledesc", 9},    {"timecode", 8}, {"v2i", 8},
        {"v2f", 8},         {"v2d", 16},     {"v3i", 12},
        {"v3f", 12},        {"v3d", 24},     {"deepImageState", 1}};
    for (const auto& [name, bytes] : fixed)
        if (type == name) return bytes;
    if (type == "chlist") {  // per channel a name of at most 255 characters and 16 bytes
        for (size_t at = 0; at < size;) {
            const size_t n = size_t(std::find(value + at, value + size, 0) - (value + at));
            if (at + n >= size || n > 255) return -1;
            if (n == 0) return int64_t(at + 1);
            at += n + 1 + 16;
        }
        return -1;
    }
    if (type == "stringvector") {  // strings, each after its int32 length
        size_t at = 0;
        while (at < size) {
            int32_t n;
            if (size - at < 4) return -1;
            std::memcpy(&n, value + at, 4);
            at += 4;
            if (n < 0 || size_t(n) > size - at) return -1;
            at += size_t(n);
        }
        return int64_t(at);
    }
    if (type == "preview") {  // width, height, then RGBA8 pixels
        uint32_t wh[2];
        if (size < 8) return -1;
        std::memcpy(wh, value, 8);
        return int64_t(std::min<uint64_t>(8 + uint64_t(wh[0]) * wh[1] * 4, uint64_t(1) << 62));
    }
    if (type == "floatvector") return int64_t(size - size % 4);
    return int64_t(size);
}

// What OpenEXR allocates for a part from its header alone: the offset table (8 bytes per
// chunk), a chunk's line or tile buffer and, when read whole, its pixels.
struct PartNeeds {
    int64_t chunks = -1;
    double buffer_bytes = 0.0, pixel_bytes = 0.0;
};

// One header: its attributes, each within the file, and what the part needs.
PartNeeds readHeader(Cursor& c, bool tiled) {
    int64_t chunks = -1, width = 0, height = 0, tile_w = 0, tile_h = 0, pixel = 0;
    uint8_t compression = 0;
    for (int count = 0;; ++count) {
        if (count > 10000) c.fail("more than 10000 attributes");
        const std::string name = c.name();
        if (name.empty()) break;
        const std::string type = c.name();
        const int32_t size = c.int32();
        if (size < 0 || uint64_t(size) > c.file_size - c.at)
            c.fail("attribute '" + name + "' claims " + std::to_string(size) +
                   " bytes, more than the file has left");
        if (size_t(size) > c.bytes.size() - c.at) c.fail("headers longer than 16 MiB");
        const char* value = &c.bytes[c.at];
        if (valueBytes(type, value, size_t(size)) != int64_t(size))
            c.fail("attribute '" + name + "' of type " + type + " says it holds " +
                   std::to_string(size) + " bytes, which its value does not");
        if (name == "dataWindow" && type == "box2i" && size == 16) {
            int32_t box[4];
            std::memcpy(box, value, 16);
            width = int64_t(box[2]) - box[0] + 1;
            height = int64_t(box[3]) - box[1] + 1;
        } else if (name == "channels" && type == "chlist") {
            pixel = pixelBytes(value, size_t(size));
        } else if (name == "compression" && size == 1) {
            compression = uint8_t(value[0]);
        } else if (name == "chunkCount" && size == 4) {
            int32_t n;
            std::memcpy(&n, value, 4);
            chunks = n;
        } else if (name == "tiles" && size >= 8) {
            uint32_t t[2];
            std::memcpy(t, value, 8);
            tile_w = t[0];
            tile_h = t[1];
        }
        c.at += size_t(size);
    }
    if (width < 1 || height < 1) c.fail("a part has no data window");
    if (pixel < 0) c.fail("a channel list is cut short");
    PartNeeds needs;
    const bool tiles = tiled && tile_w > 0 && tile_h > 0;
    const int64_t lines = linesPerChunk(compression);
    // Tile counts up to 2^32 a side: their product in double, capped far above any file's
    // table (refused by the caller) so that the sum over parts cannot overflow.
    const double tile_count = double((width + tile_w - 1) / std::max<int64_t>(tile_w, 1)) *
                              double((height + tile_h - 1) / std::max<int64_t>(tile_h, 1));
    needs.chunks = chunks >= 0 ? chunks
                   : tiles     ? int64_t(std::min(tile_count, 1e15))
                               : (height + lines - 1) / lines;
    needs.buffer_bytes =
        double(pixel) * (tiles ? double(tile_w) * double(tile_h) : double(width) * double(lines));
    needs.pixel_bytes = double(pixel) * double(width) * double(height);
    return needs;
}

}  // namespace

// Headers parsed, `c` at the first offset table: every chunk's offset inside the file and the
// last chunk whole (its header: part number when multi-part, the y or tile coordinates, the
// size).
static void checkChunks(Cursor& c, const std::filesystem::path& path, int64_t chunks,
                        bool multi_part, bool tiled) {
    if (multi_part) c.at += 1;  // the empty header closing the list
    int64_t last = 0;
    for (int64_t k = 0; k < chunks; ++k) {
        int64_t offset = 0;
        if (c.bytes.size() - c.at < 8) c.fail("offset tables cut short");
        std::memcpy(&offset, &c.bytes[c.at], 8);
        c.at += 8;
        if (offset <= 0 || uint64_t(offset) >= c.file_size) c.fail("a chunk lies past the end");
        last = std::max(last, offset);
    }
    const size_t header = (multi_part ? 4 : 0) + (tiled ? 16 : 4);
    char size_bytes[4];
    std::ifstream in(path, std::ios::binary);
    in.seekg(std::streamoff(last + int64_t(header)));
    if (!in.read(size_bytes, 4)) c.fail("the last chunk is cut short");
    int32_t size;
    std::memcpy(&size, size_bytes, 4);
    if (size < 0 || uint64_t(last) + header + 4 + uint64_t(size) > c.file_size)
        c.fail("the last chunk is cut short");
}

static void walkExr(const std::filesystem::path& path, const std::string& where,
                    bool verify_chunks) {
    std::error_code ec;
    const uint64_t file_size = std::filesystem::file_size(path, ec);
    if (ec) return;  // the reader reports a missing or unreadable file
    std::ifstream in(path, std::ios::binary);
    std::vector<char> bytes(size_t(std::min<uint64_t>(file_size, kMaxHeaderBytes)));
    in.read(bytes.data(), std::streamsize(bytes.size()));
    bytes.resize(size_t(in.gcount()));
    Cursor c{bytes, file_size, 0, where};
    if (bytes.size() < 8) return;  // not OpenEXR; the image reader says what it is
    uint32_t magic;
    std::memcpy(&magic, bytes.data(), 4);
    if (magic != kMagic) return;
    c.at = 4;
    const uint32_t version = uint32_t(c.int32());
    const bool multi_part = (version & kMultiPartFlag) != 0;
    const bool tiled = (version & kTiledFlag) != 0;
    int64_t chunks = 0;
    for (int part = 0;; ++part) {
        if (part > 100000) c.fail("more than 100000 parts");
        // Every part's offset table (8 bytes an entry) is in the file, after the headers; its
        // buffers and pixels decode from it (core/limits.h fileCanHold).
        const PartNeeds needs = readHeader(c, tiled);
        chunks += needs.chunks;
        if (needs.chunks < 0 || chunks < 0 || uint64_t(chunks) > file_size / 8)
            c.fail("its parts need an offset table of " + std::to_string(chunks) +
                   " entries, more than the file holds");
        if (!fileCanHold(needs.buffer_bytes, double(file_size)) ||
            !fileCanHold(needs.pixel_bytes, double(file_size))) {
            char bytes_text[32];  // %.0f: a claim can pass int64's range
            std::snprintf(bytes_text, sizeof bytes_text, "%.0f", needs.pixel_bytes);
            c.fail("part " + std::to_string(part) + " declares " + bytes_text +
                   " bytes of pixels, more than the file's size can hold");
        }
        if (!multi_part) break;
        if (c.at < bytes.size() && bytes[c.at] == 0) break;  // the empty header ends the list
    }
    if (verify_chunks) checkChunks(c, path, chunks, multi_part, tiled);
}

void checkExrHeaders(const std::filesystem::path& path, const std::string& where) {
    walkExr(path, where, false);
}

void checkExrWritten(const std::filesystem::path& path, const std::string& where) {
    std::string ext = path.extension().string();
    for (char& ch : ext) ch = char(std::tolower(static_cast<unsigned char>(ch)));
    if (ext == ".png") {
        static const char kEnd[] = "\0\0\0\0IEND\xAE\x42\x60\x82";
        std::ifstream in(path, std::ios::binary | std::ios::ate);
        char tail[12] = {};
        const bool whole = in && in.tellg() >= 12 && in.seekg(-12, std::ios::end) &&
                           in.read(tail, 12) && std::memcmp(tail, kEnd, 12) == 0;
        if (!whole)
            throw Error(where + ": the written file is cut short (disk full or too large?)");
        return;
    }
    try {
        walkExr(path, where, true);
    } catch (const Error&) {
        throw Error(where + ": the written file is cut short (disk full or too large?)");
    }
}

}  // namespace btf
