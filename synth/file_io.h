// btf-synth's file I/O in a module loaded on first use.
//
// Debian's OpenImageIO brings 261 shared libraries: about 116 MiB resident and 0.4 s of
// dynamic linking and static initialisers on the 2-core machine of README, "Peak memory",
// most of it for formats the synthesizer never touches. A default run reads no image and
// writes one package, which core/package_write.cpp writes with OpenEXR's own library. So
// btf-synth links no OpenImageIO: the files that call it
//
//   core/image_file.cpp   readImage, writeImage
//   core/package_io.cpp   readPackage
//   synth/raw_io.cpp      the raw BTF and its slices
//   synth/import.cpp      --from-images
//
// are built a second time into the module libbtf_file_io.so (beside btf-synth, or in
// ../lib/btf from it), and btf-synth's own definitions of those functions
// (synth/file_io_forward.cpp) load the module the first time one of them is called, then
// call through the table below; a run that will use it (--raw-out, --from-raw, merge,
// --from-images, --image, a batch's resume check) loads it at its start (requireFileIo),
// and a scene naming a texture or environment file as it loads. The module holds nothing else of the project: what those files call
// (Error, the log, atomic files, package validation) comes from btf-synth, which exports its
// btf:: symbols for it (synth/file_io_exports.list), so a process has one log and one table
// of pending temporaries. Every other program and test links those four files directly
// (btf::core, btf::synth), and there requireFileIo does nothing.
#pragma once

#include "core/image.h"
#include "core/package.h"
#include "synth/raw_io.h"

#include <cstdint>
#include <filesystem>
#include <string>

namespace btf {

// What the module gives: the file functions of the headers above, by pointer.
struct FileIoModule {
    uint32_t abi = 0;  // kFileIoAbi of the build that made the module
    Image (*read_image)(const std::filesystem::path&) = nullptr;
    void (*write_image)(const std::filesystem::path&, const Image&) = nullptr;
    Package (*read_package)(const std::filesystem::path&, PackageParts, PackageForm) = nullptr;
    void (*write_raw_btf)(const std::filesystem::path&, const RawBtf&, const RawBtfInfo&) = nullptr;
    RawBtf (*read_raw_btf)(const std::filesystem::path&, RawBtfInfo*) = nullptr;
    void (*write_raw_part)(const std::filesystem::path&, const RawBtf&,
                           const RawPartInfo&) = nullptr;
    RawPartInfo (*read_raw_part_header)(const std::filesystem::path&) = nullptr;
    void (*read_raw_part)(const std::filesystem::path&, RawBtf&, RawPartInfo*) = nullptr;
    RawBtf (*import_image_set)(const std::filesystem::path&) = nullptr;
};

// A version, bumped by hand when the table or the meaning of what it passes changes, mixed
// with the sizes of the table and of the types it passes: a module of another layout (one
// copied from another build; the build makes the two together) is refused instead of called
// with the wrong layout. Not a proof of sameness: a change that keeps every size and the
// version gets through.
inline constexpr uint32_t kFileIoAbi =
    2u * 1000003u + uint32_t(sizeof(FileIoModule) + 7 * sizeof(Image) + 11 * sizeof(Package) +
                             13 * sizeof(PackageInfo) + 17 * sizeof(RawBtf) +
                             19 * sizeof(RawBtfInfo) + 23 * sizeof(RawPartInfo));

// The module's file name, and the symbol it exports: a function returning its table.
inline constexpr const char* kFileIoModuleName = "libbtf_file_io.so";
inline constexpr const char* kFileIoEntry = "btf_file_io_module";

// Throws Error, naming the folders looked in, when btf-synth's file I/O module is missing
// (nothing where the file functions are linked in), and with `load`, also loads it now, throwing when it cannot be loaded
// or is not this build's: commands call it before any long work, with `load` when they will
// read or write through it, so a broken install fails at once instead of after the trace.
void requireFileIo(bool load);

}  // namespace btf
