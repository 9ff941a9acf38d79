#include "export/zip_writer.h"

#include "core/atomic_file.h"
#include "core/error.h"

#include <zip.h>

namespace btf {
namespace {

std::string zipMessage(zip_t* archive) {
    return archive ? zip_error_strerror(zip_get_error(archive)) : "cannot create";
}

}  // namespace

void writeZip(const std::filesystem::path& zip, const std::filesystem::path& root,
              const std::vector<std::string>& names) {
    AtomicFile file(zip);
    int code = 0;
    zip_t* archive = zip_open(file.tempPath().c_str(), ZIP_CREATE | ZIP_TRUNCATE, &code);
    if (!archive) throw Error("cannot write " + zip.string() + ": zip_open failed");
    auto fail = [&](const std::string& what) {
        const std::string message =
            "cannot write " + zip.string() + ": " + what + ": " + zipMessage(archive);
        zip_discard(archive);
        return Error(message);
    };
    for (const std::string& name : names) {
        const std::string source_path = (root / name).string();
        zip_source_t* source = zip_source_file(archive, source_path.c_str(), 0, -1);
        if (!source) throw fail(name);
        const zip_int64_t index = zip_file_add(archive, name.c_str(), source, ZIP_FL_ENC_UTF_8);
        if (index < 0) {
            zip_source_free(source);
            throw fail(name);
        }
        if (zip_set_file_compression(archive, zip_uint64_t(index), ZIP_CM_STORE, 0) != 0)
            throw fail(name);
    }
    // libzip reads the files and writes the archive here.
    if (zip_close(archive) != 0) throw fail("closing");
    file.commit();
}

}  // namespace btf
