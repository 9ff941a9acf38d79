// Hard-edged generators: the "Objects" surface (boxes, cylinders, pyramids on a plane) and
// the "Text" surface (raised letters from a built-in bitmap font), thesis section 5.2.
#include "core/generators_internal.h"

#include <array>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

namespace btf::gen {

namespace {

// A 5 x 7 pixel font drawn for this project: 7 rows of 5 columns, '#' = raised.
using Glyph = std::array<const char*, 7>;
const std::map<char, Glyph>& font() {
    static const std::map<char, Glyph> glyphs = {
        {'A', {".###.", "#...#", "#...#", "#####", "#...#", "#...#", "#...#"}},
        {'B', {"####.", "#...#", "#...#", "####.", "#...#", "#...#", "####."}},
        {'C', {".###.", "#...#", "#....", "#....", "#....", "#...#", ".###."}},
        {'D', {"###..", "#..#.", "#...#", "#...#", "#...#", "#..#.", "###.."}},
        {'E', {"#####", "#....", "#....", "####.", "#....", "#....", "#####"}},
        {'F', {"#####", "#....", "#....", "####.", "#....", "#....", "#...."}},
        {'G', {".###.", "#...#", "#....", "#.###", "#...#", "#...#", ".####"}},
        {'H', {"#...#", "#...#", "#...#", "#####", "#...#", "#...#", "#...#"}},
        {'I', {".###.", "..#..", "..#..", "..#..", "..#..", "..#..", ".###."}},
        {'J', {"..###", "...#.", "...#.", "...#.", "...#.", "#..#.", ".##.."}},
        {'K', {"#...#", "#..#.", "#.#..", "##...", "#.#..", "#..#.", "#...#"}},
        {'L', {"#....", "#....", "#....", "#....", "#....", "#....", "#####"}},
        {'M', {"#...#", "##.##", "#.#.#", "#.#.#", "#...#", "#...#", "#...#"}},
        {'N', {"#...#", "#...#", "##..#", "#.#.#", "#..##", "#...#", "#...#"}},
        {'O', {".###.", "#...#", "#...#", "#...#", "#...#", "#...#", ".###."}},
        {'P', {"####.", "#...#", "#...#", "####.", "#....", "#....", "#...."}},
        {'Q', {".###.", "#...#", "#...#", "#...#", "#.#.#", "#..#.", ".##.#"}},
        {'R', {"####.", "#...#", "#...#", "####.", "#.#..", "#..#.", "#...#"}},
        {'S', {".####", "#....", "#....", ".###.", "....#", "....#", "####."}},
        {'T', {"#####", "..#..", "..#..", "..#..", "..#..", "..#..", "..#.."}},
        {'U', {"#...#", "#...#", "#...#", "#...#", "#...#", "#...#", ".###."}},
        {'V', {"#...#", "#...#", "#...#", "#...#", "#...#", ".#.#.", "..#.."}},
        {'W', {"#...#", "#...#", "#...#", "#.#.#", "#.#.#", "#.#.#", ".#.#."}},
        {'X', {"#...#", "#...#", ".#.#.", "..#..", ".#.#.", "#...#", "#...#"}},
        {'Y', {"#...#", "#...#", ".#.#.", "..#..", "..#..", "..#..", "..#.."}},
        {'Z', {"#####", "....#", "...#.", "..#..", ".#...", "#....", "#####"}},
        {'0', {".###.", "#...#", "#..##", "#.#.#", "##..#", "#...#", ".###."}},
        {'1', {"..#..", ".##..", "..#..", "..#..", "..#..", "..#..", ".###."}},
        {'2', {".###.", "#...#", "....#", "...#.", "..#..", ".#...", "#####"}},
        {'3', {"####.", "....#", "....#", ".###.", "....#", "....#", "####."}},
        {'4', {"...#.", "..##.", ".#.#.", "#..#.", "#####", "...#.", "...#."}},
        {'5', {"#####", "#....", "####.", "....#", "....#", "#...#", ".###."}},
        {'6', {"..##.", ".#...", "#....", "####.", "#...#", "#...#", ".###."}},
        {'7', {"#####", "....#", "...#.", "..#..", ".#...", ".#...", ".#..."}},
        {'8', {".###.", "#...#", "#...#", ".###.", "#...#", "#...#", ".###."}},
        {'9', {".###.", "#...#", "#...#", ".####", "....#", "...#.", ".##.."}},
        {' ', {".....", ".....", ".....", ".....", ".....", ".....", "....."}},
        {'.', {".....", ".....", ".....", ".....", ".....", ".##..", ".##.."}},
        {',', {".....", ".....", ".....", ".....", ".##..", "..#..", ".#..."}},
        {'!', {"..#..", "..#..", "..#..", "..#..", "..#..", ".....", "..#.."}},
        {'?', {".###.", "#...#", "....#", "...#.", "..#..", ".....", "..#.."}},
        {'-', {".....", ".....", ".....", "#####", ".....", ".....", "....."}},
        {':', {".....", ".##..", ".##..", ".....", ".##..", ".##..", "....."}},
        {';', {".....", ".##..", ".##..", ".....", ".##..", "..#..", ".#..."}},
    };
    return glyphs;
}

char glyphKey(char c) {
    return (c >= 'a' && c <= 'z') ? char(c - 'a' + 'A') : c;
}

std::vector<std::string> splitLines(const std::string& text) {
    std::vector<std::string> lines(1);
    for (char c : text) {
        if (c == '\n')
            lines.emplace_back();
        else
            lines.back() += c;
    }
    return lines;
}

enum class Kind { Box, Cylinder, Pyramid };
struct Shape {
    Kind kind;
    double x, y, half, radius, angle, top;
};

double wrapDelta(double d, bool tiled) {
    return tiled ? d - std::round(d) : d;
}

}  // namespace

std::string textProblem(const std::string& text) {
    for (char c : text) {
        if (c == '\n' || font().count(glyphKey(c))) continue;
        char hex[8];
        std::snprintf(hex, sizeof hex, "\\x%02x", unsigned(static_cast<unsigned char>(c)));
        const std::string shown = (c >= 32 && c < 127) ? std::string(1, c) : std::string(hex);
        return "character '" + shown +
               "' is not in the built-in font (A-Z, 0-9, space, . , ! ? - : ; and \\n)";
    }
    return "";
}

// Letters at height 1 on a plane at 0, font pixels square in (u, v), the block of lines
// centred (each line centred on its own) inside the margin.
Image runText(const GeneratorInput& in) {
    const std::vector<std::string> lines = splitLines(in.params.at("text").get<std::string>());
    const double margin = num(in, "margin");
    size_t columns = 0;
    for (const auto& line : lines) columns = std::max(columns, line.size());
    Image image(in.width, in.height, 1);
    if (columns == 0) return image;
    // Each character is 6 font pixels wide (5 + spacing), each line 8 tall (7 + spacing);
    // the last spacing is dropped.
    const double width_px = 6.0 * double(columns) - 1.0,
                 height_px = 8.0 * double(lines.size()) - 1.0;
    const double px = (1.0 - 2.0 * margin) / std::max(width_px, height_px);
    const double x0 = 0.5 - 0.5 * width_px * px, y_top = 0.5 + 0.5 * height_px * px;
    for (int j = 0; j < in.height; ++j)
        for (int i = 0; i < in.width; ++i) {
            const double fx = (gridU(i, in.width, in.tiled) - x0) / px;
            const double fy = (y_top - gridV(j, in.height, in.tiled)) / px;
            if (fx < 0.0 || fy < 0.0) continue;
            const size_t row = size_t(fy), col = size_t(fx);
            const size_t line = row / 8, r = row % 8;
            if (line >= lines.size() || r == 7) continue;
            const std::string& text = lines[line];
            const size_t offset = 3 * (columns - text.size());  // centres the line
            if (col < offset) continue;
            const size_t ch = (col - offset) / 6, c = (col - offset) % 6;
            if (ch >= text.size() || c == 5) continue;
            if (font().at(glyphKey(text[ch]))[r][c] == '#') image.at(i, j) = 1.0f;
        }
    return image;
}

// Grey by height: letters and plane in two shades, R = G = B everywhere.
Image runTextAlbedo(const GeneratorInput& in) {
    const Image& height = *in.height_map;
    const float plane = float(num(in, "plane")), text = float(num(in, "text"));
    const double threshold = num(in, "threshold");
    const float sigma = float(num(in, "sigma"));
    Image image(in.width, in.height, 4);
    for (int j = 0; j < in.height; ++j)
        for (int i = 0; i < in.width; ++i) {
            const float g = height.at(i, j) > threshold ? text : plane;
            float* t = image.texel(i, j);
            t[0] = t[1] = t[2] = g;
            t[3] = sigma;
        }
    return image;
}

// Objects with vertical walls (hard silhouettes and shadows): boxes and pyramids turned by
// a random angle, cylinders; placed by rejection so their bounding circles keep `spacing`
// apart (and, when not tiled, inside the square). Kinds cycle box, cylinder, pyramid.
Image runObjects(const GeneratorInput& in) {
    const int count = integer(in, "count");
    const double size_lo = std::min(num(in, "min_size"), num(in, "max_size"));
    const double size_hi = std::max(num(in, "min_size"), num(in, "max_size"));
    const double top_lo = std::min(num(in, "min_height"), num(in, "max_height"));
    const double top_hi = std::max(num(in, "min_height"), num(in, "max_height"));
    const double spacing = num(in, "spacing");
    Random random(seed(in));

    std::vector<Shape> shapes;
    for (int k = 0; k < count; ++k) {
        const Kind kind = Kind(k % 3);
        for (int attempt = 0; attempt < 200; ++attempt) {
            Shape s{kind, 0, 0, 0, 0, 0, 0};
            s.half = 0.5 * random.uniform(size_lo, size_hi);
            s.radius = kind == Kind::Cylinder ? s.half : s.half * std::sqrt(2.0);
            s.angle = kind == Kind::Cylinder ? 0.0 : random.uniform(0.0, 1.5707963267948966);
            s.top = random.uniform(top_lo, top_hi);
            const double lo = in.tiled ? 0.0 : s.radius + spacing;
            const double hi = in.tiled ? 1.0 : 1.0 - s.radius - spacing;
            if (lo > hi) continue;  // too big for the square
            s.x = random.uniform(lo, hi);
            s.y = random.uniform(lo, hi);
            bool free = true;
            for (const Shape& o : shapes) {
                const double dx = wrapDelta(s.x - o.x, in.tiled),
                             dy = wrapDelta(s.y - o.y, in.tiled);
                free = free && std::hypot(dx, dy) >= s.radius + o.radius + spacing;
            }
            if (!free) continue;
            shapes.push_back(s);
            break;
        }
    }

    Image image(in.width, in.height, 1);
    for (int j = 0; j < in.height; ++j)
        for (int i = 0; i < in.width; ++i) {
            const double u = gridU(i, in.width, in.tiled), v = gridV(j, in.height, in.tiled);
            float h = 0.0f;
            for (const Shape& s : shapes) {
                const double dx = wrapDelta(u - s.x, in.tiled), dy = wrapDelta(v - s.y, in.tiled);
                if (dx * dx + dy * dy > s.radius * s.radius) continue;
                const double c = std::cos(s.angle), sn = std::sin(s.angle);
                const double x = std::abs(c * dx + sn * dy), y = std::abs(-sn * dx + c * dy);
                double sh = 0.0;
                switch (s.kind) {
                    case Kind::Box:
                        sh = (x <= s.half && y <= s.half) ? s.top : 0.0;
                        break;
                    case Kind::Cylinder:
                        sh = s.top;
                        break;  // inside the radius already
                    case Kind::Pyramid:
                        sh = s.top * std::max(0.0, 1.0 - std::max(x, y) / s.half);
                }
                h = std::max(h, float(sh));
            }
            image.at(i, j) = h;
        }
    return image;
}

}  // namespace btf::gen
