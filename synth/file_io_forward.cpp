// btf-synth's definitions of the file functions (synth/file_io.h): each loads
// libbtf_file_io.so on first use and calls the module's own. Built into btf-synth only; every
// other program links core/image_file.cpp, core/package_io.cpp, synth/raw_io.cpp and
// synth/import.cpp instead.
#include "synth/file_io.h"

#include "core/error.h"
#include "core/log.h"
#include "synth/import.h"

#include <dlfcn.h>

#include <cstdio>
#include <system_error>
#include <vector>

namespace btf {
namespace {

namespace fs = std::filesystem;

// The module's places: beside the executable (the build tree), or ../lib/btf from it (an
// installed tree).
std::vector<fs::path> modulePlaces() {
    std::error_code ec;
    const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    const fs::path folder = ec ? fs::current_path(ec) : exe.parent_path();
    return {folder / kFileIoModuleName, folder.parent_path() / "lib" / "btf" / kFileIoModuleName};
}

fs::path findModule() {
    std::string looked;
    for (const fs::path& place : modulePlaces()) {
        std::error_code ec;
        if (fs::is_regular_file(place, ec)) return place;
        looked += (looked.empty() ? "" : ", ") + place.parent_path().lexically_normal().string();
    }
    throw Error(std::string("btf-synth's file I/O module ") + kFileIoModuleName +
                " is missing (looked in " + looked +
                "); it is built beside btf-synth: keep the two together");
}

const FileIoModule& loadModule() {
    const fs::path path = findModule();
    const Timer timer;
    void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!handle) {
        const char* why = dlerror();
        throw Error("cannot load " + path.string() + ": " + (why ? why : "dlopen failed"));
    }
    // A refused module stays loaded: the run stops, and unloading OpenImageIO's libraries
    // (their exit handlers, their threads) is not safe to try.
    const auto refuse = [&](const std::string& why) { return Error(path.string() + why); };
    using Entry = const FileIoModule* (*)();
    const auto entry = reinterpret_cast<Entry>(dlsym(handle, kFileIoEntry));
    const FileIoModule* table = entry ? entry() : nullptr;
    if (!table) throw refuse(std::string(" has no ") + kFileIoEntry + "(): not btf-synth's module");
    if (table->abi != kFileIoAbi)
        throw refuse(" is from another build than btf-synth (its ABI " +
                     std::to_string(table->abi) + ", btf-synth's " + std::to_string(kFileIoAbi) +
                     "): rebuild both");
    // The module's own functions, never these forwarders (it links with
    // -Bsymbolic-functions): a table of forwarders would call itself forever.
    if (table->read_image == &readImage || table->read_package == &readPackage)
        throw refuse(
            " resolves its file functions to btf-synth's own: link it with "
            "-Bsymbolic-functions");
    char seconds[32];
    std::snprintf(seconds, sizeof seconds, "%.2f", timer.seconds());
    logVerbose("file I/O: loaded " + path.string() + " in " + seconds + " s");
    return *table;  // never unloaded: the process may hold objects the module made
}

// Loaded once, by whichever thread comes first; a failed load throws and is tried again by
// the next call.
const FileIoModule& module() {
    static const FileIoModule& table = loadModule();
    return table;
}

}  // namespace

void requireFileIo(bool load) {
    if (load)
        module();
    else
        findModule();
}

Image readImage(const fs::path& path) {
    return module().read_image(path);
}

void writeImage(const fs::path& path, const Image& image) {
    module().write_image(path, image);
}

Package readPackage(const fs::path& path, PackageParts parts, PackageForm form) {
    return module().read_package(path, parts, form);
}

void writeRawBtf(const fs::path& path, const RawBtf& raw, const RawBtfInfo& info) {
    module().write_raw_btf(path, raw, info);
}

RawBtf readRawBtf(const fs::path& path, RawBtfInfo* info) {
    return module().read_raw_btf(path, info);
}

void writeRawPart(const fs::path& path, const RawBtf& raw, const RawPartInfo& info) {
    module().write_raw_part(path, raw, info);
}

RawPartInfo readRawPartHeader(const fs::path& path) {
    return module().read_raw_part_header(path);
}

void readRawPart(const fs::path& path, RawBtf& raw, RawPartInfo* info) {
    module().read_raw_part(path, raw, info);
}

RawBtf importImageSet(const fs::path& path) {
    return module().import_image_set(path);
}

}  // namespace btf
