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

namespace {

// An archive opened for reading, closed on every path out.
struct ZipReader {
    explicit ZipReader(const std::filesystem::path& zip) : path(zip) {
        int code = 0;
        archive = zip_open(zip.c_str(), ZIP_RDONLY, &code);
        if (!archive) throw Error(zip.string() + ": not a readable zip file");
    }
    ~ZipReader() { zip_discard(archive); }
    ZipReader(const ZipReader&) = delete;
    ZipReader& operator=(const ZipReader&) = delete;
    const std::filesystem::path& path;
    zip_t* archive = nullptr;
};

}  // namespace

std::vector<std::string> zipEntryNames(const std::filesystem::path& zip) {
    ZipReader reader(zip);
    std::vector<std::string> names;
    const zip_int64_t count = zip_get_num_entries(reader.archive, 0);
    for (zip_int64_t i = 0; i < count; ++i) {
        const char* name = zip_get_name(reader.archive, zip_uint64_t(i), ZIP_FL_ENC_GUESS);
        if (!name) throw Error(zip.string() + ": " + zipMessage(reader.archive));
        names.push_back(name);
    }
    return names;
}

std::string zipEntry(const std::filesystem::path& zip, const std::string& name) {
    ZipReader reader(zip);
    zip_stat_t stat;
    if (zip_stat(reader.archive, name.c_str(), 0, &stat) != 0 || !(stat.valid & ZIP_STAT_SIZE))
        throw Error(zip.string() + ": no entry " + name);
    zip_file_t* file = zip_fopen(reader.archive, name.c_str(), 0);
    if (!file) throw Error(zip.string() + ": cannot open " + name);
    std::string bytes(size_t(stat.size), '\0');
    const zip_int64_t read = zip_fread(file, bytes.data(), stat.size);
    zip_fclose(file);
    if (read < 0 || zip_uint64_t(read) != stat.size)
        throw Error(zip.string() + ": cannot read " + name);
    return bytes;
}

}  // namespace btf
