// Atomic output: write to a temporary file beside the target, rename over it on commit.
// An interrupted or failed write leaves the target as it was and no temporary behind; a
// killed one (SIGKILL, a crash) leaves a temporary that the next write of the target removes.
#pragma once

#include <filesystem>
#include <string>

namespace btf {

class AtomicFile {
public:
    explicit AtomicFile(std::filesystem::path target);
    ~AtomicFile();  // removes the temporary unless commit() succeeded
    AtomicFile(const AtomicFile&) = delete;
    AtomicFile& operator=(const AtomicFile&) = delete;

    // Where to write. Keeps the target's extension so format-by-extension writers work.
    const std::filesystem::path& tempPath() const { return temp_; }
    const std::filesystem::path& target() const { return target_; }
    // Renames the temporary onto the target. Throws Error if that fails.
    void commit();

private:
    std::filesystem::path target_;
    std::filesystem::path temp_;
    bool committed_ = false;
};

// Removes the temporaries that writers of `target` killed on this host left behind
// (".STEM.tmp-HOST-PID-N.EXT" whose PID no longer runs, files or folders); returns how many.
// Every AtomicFile calls it for its target first, so the next write of a file cleans up after
// a kill -9.
int removeStaleTemporaries(const std::filesystem::path& target);

// A fresh temporary name beside `target` for this process, ".STEM.tmp-HOST-PID-N.EXT": the
// name AtomicFile writes to, for writers that fill a temporary folder and rename it.
std::filesystem::path temporaryPathFor(const std::filesystem::path& target);

// Writes `text` to `path` through an AtomicFile. Throws Error "cannot write PATH" when the
// temporary cannot be written (a missing folder, a full disk) or renamed; the target is then
// as it was and no temporary is left.
void writeTextAtomic(const std::filesystem::path& path, const std::string& text);

// Throws Error "FLAG PATH: folder DIR does not exist" unless the folder `path` is written into
// exists: checked before any work, so a long run cannot fail at its very end.
void requireOutputFolder(const std::filesystem::path& path, const char* flag);

// Removes every live AtomicFile's temporary; called from the SIGINT/SIGTERM handler so an
// interrupted run leaves no partial file. Async-signal-safe (unlink only).
void removePendingTempFiles() noexcept;

// Installs SIGINT/SIGTERM handlers that remove pending temporaries and exit(130).
void installInterruptCleanup();

}  // namespace btf
