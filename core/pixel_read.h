// Reading a whole image part as one pixel type in bounded memory. OpenImageIO's read_image
// converts a scanline part through a scratch buffer of about 64 MiB, whatever the part's
// size; these read the stored (native) rows in bands and convert each band with the same
// conversion OpenImageIO uses (convert_pixel_values, convert_image), so the values are the
// same and a part costs at most one band beyond its destination.
#pragma once

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cstddef>
#include <memory>

namespace btf {

namespace pixel_read_detail {

// Rows per band: about 4 MiB of stored rows, in whole blocks of 32 rows (OpenEXR's PIZ, B44
// and DWAA block height; ZIP's 16 divides it) so that no block is decoded twice.
inline int bandRows(size_t row_bytes, int height) {
    constexpr size_t kBandBytes = size_t(4) << 20;
    size_t rows = std::max<size_t>(1, kBandBytes / std::max<size_t>(1, row_bytes));
    if (rows >= 32) rows -= rows % 32;
    return int(std::min<size_t>(rows, size_t(height)));
}

// Converts `rows` stored rows in `band` to `type` at `out`, channel by channel where the
// channels have formats of their own.
inline bool convertBand(const OIIO::ImageSpec& spec, const char* band, int rows,
                        OIIO::TypeDesc type, char* out) {
    const int n = spec.nchannels;
    if (spec.channelformats.empty())
        return OIIO::convert_pixel_values(spec.format, band, type, out, rows * spec.width * n);
    const OIIO::stride_t in_pixel = OIIO::stride_t(spec.pixel_bytes(true));
    const OIIO::stride_t out_pixel = OIIO::stride_t(type.size()) * n;
    size_t offset = 0;
    for (int c = 0; c < n; ++c) {
        const OIIO::TypeDesc format = spec.channelformats[size_t(c)];
        if (!OIIO::convert_image(1, spec.width, rows, 1, band + offset, format, in_pixel,
                                 in_pixel * spec.width, OIIO::AutoStride,
                                 out + size_t(c) * type.size(), type, out_pixel,
                                 out_pixel * spec.width, OIIO::AutoStride))
            return false;
        offset += format.size();
    }
    return true;
}

}  // namespace pixel_read_detail

// Every channel of part `subimage` (mip level 0) of `in` as `type` into `data`, which holds
// width x height x nchannels values of `type`. False with the reader's error set on failure,
// as read_image. Tiled or volume parts go through read_image itself.
inline bool readPixels(OIIO::ImageInput& in, int subimage, OIIO::TypeDesc type, void* data) {
    if (!in.seek_subimage(subimage, 0)) return false;
    const OIIO::ImageSpec spec = in.spec_dimensions(subimage, 0);
    const int y0 = spec.y, y1 = spec.y + spec.height, n = spec.nchannels;
    if (spec.tile_width != 0 || spec.depth != 1 ||
        (!spec.channelformats.empty() && spec.channelformats.size() != size_t(n)))
        return in.read_image(subimage, 0, 0, n, type, data);
    if (type == spec.format && spec.channelformats.empty())
        return in.read_scanlines(subimage, 0, y0, y1, 0, 0, n, OIIO::TypeDesc::UNKNOWN, data);
    const size_t row_bytes = spec.scanline_bytes(true);
    const int rows = pixel_read_detail::bandRows(row_bytes, spec.height);
    // new[] without (): each band is read whole before it is converted
    const std::unique_ptr<char[]> band(new char[row_bytes * size_t(rows)]);
    const size_t out_row = size_t(spec.width) * size_t(n) * type.size();
    char* out = static_cast<char*>(data);
    for (int y = y0; y < y1; y += rows) {
        const int h = std::min(rows, y1 - y);
        if (!in.read_scanlines(subimage, 0, y, y + h, 0, 0, n, OIIO::TypeDesc::UNKNOWN,
                               band.get()) ||
            !pixel_read_detail::convertBand(spec, band.get(), h, type, out))
            return false;
        out += out_row * size_t(h);
    }
    return true;
}

}  // namespace btf
