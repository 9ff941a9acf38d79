#include "synth/import.h"

#include "core/error.h"
#include "core/limits.h"
#include "core/math.h"
#include "core/package_storage.h"
#include "synth/import_names.h"

#include <OpenImageIO/imageio.h>
#include <tbb/parallel_for.h>
#include <zip.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <optional>
#include <random>

namespace btf {
namespace {

namespace fs = std::filesystem;

struct SetFile {
    std::string name;  // as listed (the folder's file name, or the zip entry)
    fs::path path;     // where it is read from
    ImageSetName angles;
};

// A zip's entries extracted into a temporary folder, removed on every path out.
struct Extracted {
    fs::path folder;
    ~Extracted() {
        std::error_code ec;
        if (!folder.empty()) fs::remove_all(folder, ec);
    }
};

fs::path temporaryFolder() {
    std::random_device random;
    const fs::path folder = fs::temp_directory_path() /
                            ("btf-import-" + std::to_string(random()) + std::to_string(random()));
    fs::create_directories(folder);
    return folder;
}

std::string baseName(const std::string& entry) {
    const size_t slash = entry.find_last_of('/');
    return slash == std::string::npos ? entry : entry.substr(slash + 1);
}

// Writes entry `index` of `archive` to `target`.
void extractEntry(zip_t* archive, zip_uint64_t index, const std::string& name,
                  const fs::path& target, const std::string& where) {
    zip_file_t* file = zip_fopen_index(archive, index, 0);
    if (!file) throw Error(where + ": " + name + ": cannot read the entry");
    std::ofstream out(target, std::ios::binary);
    char buffer[1 << 16];
    zip_int64_t n = 0;
    while ((n = zip_fread(file, buffer, sizeof(buffer))) > 0) out.write(buffer, n);
    zip_fclose(file);
    if (n < 0 || !out) throw Error(where + ": " + name + ": cannot extract the entry");
}

std::vector<std::pair<std::string, fs::path>> zipFiles(const fs::path& zip, Extracted& extracted) {
    const std::string where = "--from-images " + zip.string();
    int code = 0;
    zip_t* archive = zip_open(zip.c_str(), ZIP_RDONLY, &code);
    if (!archive) throw Error(where + ": not a readable zip file");
    std::vector<std::pair<std::string, fs::path>> files;
    try {
        extracted.folder = temporaryFolder();
        const zip_int64_t entries = zip_get_num_entries(archive, 0);
        for (zip_int64_t i = 0; i < entries; ++i) {
            const char* raw_name = zip_get_name(archive, zip_uint64_t(i), 0);
            const std::string name = raw_name ? raw_name : "";
            const std::string base = baseName(name);
            if (base.empty() || base[0] == '.' || name.rfind("__MACOSX/", 0) == 0) continue;
            const fs::path target = extracted.folder / std::to_string(i);
            extractEntry(archive, zip_uint64_t(i), name, target, where);
            files.emplace_back(name, target);
        }
    } catch (...) {
        zip_discard(archive);
        throw;
    }
    zip_discard(archive);
    return files;
}

bool hidden(const std::string& name) {
    return name.empty() || name[0] == '.';
}

// A folder's images: its own files, or one level of view folders (the UTIA database's
// tv%03d_pv%03d/ layout, which btf-export writes); never both, so that no layout is guessed.
std::vector<std::pair<std::string, fs::path>> folderFiles(const fs::path& folder,
                                                          const std::string& where) {
    std::vector<std::pair<std::string, fs::path>> files;
    for (const fs::directory_entry& e : fs::directory_iterator(folder)) {
        const std::string name = e.path().filename().string();
        if (hidden(name)) continue;
        if (e.is_regular_file()) files.emplace_back(name, e.path());
        if (!e.is_directory()) continue;
        for (const fs::directory_entry& f : fs::directory_iterator(e.path())) {
            const std::string inner = f.path().filename().string();
            if (hidden(inner)) continue;
            const std::string listed = name + "/" + inner;
            if (f.is_directory())
                throw Error(where + ": " + listed +
                            ": a folder inside a view folder (images are read from the folder "
                            "or from one level of view folders)");
            if (f.is_regular_file()) files.emplace_back(listed, f.path());
        }
    }
    std::sort(files.begin(), files.end());
    const auto top = std::find_if(files.begin(), files.end(), [](const auto& f) {
        return f.first.find('/') == std::string::npos;
    });
    const auto nested = std::find_if(files.begin(), files.end(), [](const auto& f) {
        return f.first.find('/') != std::string::npos;
    });
    if (top != files.end() && nested != files.end())
        throw Error(where + ": " + top->first + ": an image beside view folders (" + nested->first +
                    "); a set is one folder of images or one folder per view");
    return files;
}

// A view folder named tv%03d_pv%03d (in a folder or a zip) must hold that view's images only.
void checkViewFolder(const std::string& listed, const ImageSetName& angles,
                     const std::string& where) {
    const size_t slash = listed.find_last_of('/');
    if (slash == std::string::npos || slash == 0) return;
    const size_t before = listed.find_last_of('/', slash - 1);
    const size_t start = before == std::string::npos ? 0 : before + 1;
    const std::string folder = listed.substr(start, slash - start);
    int theta = 0, phi = 0;
    char end = 0;
    if (folder.size() != 11 ||
        std::sscanf(folder.c_str(), "tv%3d_pv%3d%c", &theta, &phi, &end) != 2)
        return;
    // The pole's phi is arbitrary (setOfFiles).
    if (theta == angles.view_theta && (theta == 0 || phi == angles.view_phi)) return;
    throw Error(where + ": " + listed + ": its view is not the view of its folder " + folder + "/");
}

std::vector<SetFile> listSet(const fs::path& path, Extracted& extracted) {
    const std::string where = "--from-images " + path.string();
    std::error_code ec;
    if (!fs::exists(path, ec)) throw Error(where + ": not found");
    const auto listed =
        fs::is_directory(path, ec) ? folderFiles(path, where) : zipFiles(path, extracted);
    std::vector<SetFile> files;
    std::optional<ImageSetNaming> naming;
    for (const auto& [name, file] : listed) {
        const std::optional<ImageSetName> angles = parseImageSetName(baseName(name));
        if (!angles)
            throw Error(where + ": " + name +
                        ": unknown naming (expected \"tl%03d pl%03d tv%03d pv%03d.jpg\" or "
                        "\"tl%03d_pl%03d_tv%03d_pv%03d.png|exr\")");
        if (naming && *naming != angles->naming)
            throw Error(where + ": " + name + ": mixes the UBO2003 and UTIA namings");
        naming = angles->naming;
        checkViewFolder(name, *angles, where);
        files.push_back({name, file, *angles});
    }
    if (files.empty()) throw Error(where + ": no images");
    return files;
}

// The direction set of the names: their distinct view and light angles must be one set.
DirectionSet setOfFiles(const std::vector<SetFile>& files, const std::string& where) {
    std::map<std::pair<int, int>, int> views, lights;
    // The pole's phi is arbitrary: all of its names are one direction.
    auto key = [](int theta, int phi) { return std::pair<int, int>(theta, theta == 0 ? 0 : phi); };
    for (const SetFile& f : files) {
        views[key(f.angles.view_theta, f.angles.view_phi)] = 1;
        lights[key(f.angles.light_theta, f.angles.light_phi)] = 1;
    }
    std::vector<std::pair<int, int>> angles;
    for (const auto& [a, unused] : views) angles.push_back(a);
    std::vector<std::pair<int, int>> light_angles;
    for (const auto& [a, unused] : lights) light_angles.push_back(a);
    if (angles != light_angles)
        throw Error(where + ": the view and light angles of the names are not the same set");
    try {
        return directionSetFromAngles(angles);
    } catch (const Error& e) {
        throw Error(where + ": " + e.what());
    }
}

float srgbToLinear(float v) {
    const double x = std::clamp(double(v), 0.0, 1.0);
    return float(x <= 0.04045 ? x / 12.92 : std::pow((x + 0.055) / 1.055, 2.4));
}

// One image into raw (view, light): RGB, linear.
void readInto(const SetFile& f, RawBtf& raw, int view, int light, const std::string& where) {
    auto in = OIIO::ImageInput::open(f.path.string());
    if (!in) throw Error(where + ": " + f.name + ": cannot read: " + OIIO::geterror());
    const OIIO::ImageSpec& spec = in->spec();
    const int r = raw.resolution;
    if (spec.width != r || spec.height != r)
        throw Error(where + ": " + f.name + ": " + std::to_string(spec.width) + " x " +
                    std::to_string(spec.height) + " pixels, the set's first image has " +
                    std::to_string(r) + " x " + std::to_string(r));
    const int channels = spec.nchannels;
    std::vector<float> pixels(size_t(r) * r * size_t(channels));
    const bool eight_bit = spec.format == OIIO::TypeDesc::UINT8;
    std::vector<unsigned char> codes(eight_bit ? pixels.size() : 0);
    const bool ok = eight_bit
                        ? in->read_image(0, 0, 0, channels, OIIO::TypeDesc::UINT8, codes.data())
                        : in->read_image(0, 0, 0, channels, OIIO::TypeDesc::FLOAT, pixels.data());
    if (!ok) throw Error(where + ": " + f.name + ": cannot read: " + in->geterror());
    const bool linear = f.angles.extension == "exr";
    float* out = raw.image(view, light);
    for (size_t p = 0; p < size_t(r) * r; ++p) {
        for (int c = 0; c < 3; ++c) {
            const size_t i = p * size_t(channels) + size_t(std::min(c, channels - 1));
            // 8-bit codes decode exactly as the package's srgb8 storage decodes them.
            const float v = eight_bit ? srgb8Value(codes[i])
                            : linear  ? pixels[i]
                                      : srgbToLinear(pixels[i]);
            if (!std::isfinite(v) || v < 0.0f)
                throw Error(where + ": " + f.name + ": a pixel is negative or not finite");
            out[p * 3 + size_t(c)] = v;
        }
    }
}

// The side of the set's images, from its first file.
int firstSide(const SetFile& f, const std::string& where) {
    auto in = OIIO::ImageInput::open(f.path.string());
    if (!in) throw Error(where + ": " + f.name + ": cannot read: " + OIIO::geterror());
    const int w = in->spec().width, h = in->spec().height;
    if (w != h || !kResolution.admits(w) || !isPowerOfTwo(w))
        throw Error(where + ": " + f.name + ": " + std::to_string(w) + " x " + std::to_string(h) +
                    " pixels; images must be square with a power-of-two side in " +
                    rangeText(kResolution));
    return w;
}

}  // namespace

RawBtf importImageSet(const fs::path& path) {
    const std::string where = "--from-images " + path.string();
    Extracted extracted;
    const std::vector<SetFile> files = listSet(path, extracted);
    const DirectionSet set = setOfFiles(files, where);
    const int n = set.count();
    RawBtf raw(firstSide(files.front(), where), set);
    std::vector<int> owner(size_t(n) * size_t(n), -1);
    std::vector<std::pair<int, int>> pair_of(files.size());
    for (size_t i = 0; i < files.size(); ++i) {
        const ImageSetName& a = files[i].angles;
        const int view = set.find(float(a.view_theta), float(a.view_phi));
        const int light = set.find(float(a.light_theta), float(a.light_phi));
        int& slot = owner[size_t(view) * size_t(n) + size_t(light)];
        if (slot >= 0)
            throw Error(where + ": " + files[i].name + ": the same angles as " +
                        files[size_t(slot)].name);
        slot = int(i);
        pair_of[i] = {view, light};
    }
    for (size_t j = 0; j < owner.size(); ++j) {
        if (owner[j] >= 0) continue;
        const Direction v = set.direction(int(j) / n), l = set.direction(int(j) % n);
        char name[64];
        std::snprintf(name, sizeof(name), "tl%03d pl%03d tv%03d pv%03d",
                      int(std::lround(degrees(l.theta))), int(std::lround(degrees(l.phi))),
                      int(std::lround(degrees(v.theta))), int(std::lround(degrees(v.phi))));
        throw Error(where + ": missing the image of " + name + " (" + std::to_string(files.size()) +
                    " of " + std::to_string(size_t(n) * n) + " images)");
    }
    tbb::parallel_for(size_t(0), files.size(), [&](size_t i) {
        readInto(files[i], raw, pair_of[i].first, pair_of[i].second, where);
    });
    std::fill(raw.mask.begin(), raw.mask.end(), 1.0f);
    return raw;
}

}  // namespace btf
