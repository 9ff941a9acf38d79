#include "core/atomic_file.h"

#include "core/error.h"

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <mutex>
#include <random>

namespace btf {
namespace {

// Fixed-size table of pending temporaries, readable from a signal handler without locks.
constexpr int kMaxPending = 64;
constexpr size_t kMaxPath = 4096;
char g_pending[kMaxPending][kMaxPath];
std::atomic<bool> g_used[kMaxPending];
std::mutex g_register_mutex;

int registerPending(const std::filesystem::path& p) {
    const std::string s = p.string();
    if (s.size() >= kMaxPath) return -1;
    std::lock_guard<std::mutex> lock(g_register_mutex);
    for (int i = 0; i < kMaxPending; ++i) {
        if (!g_used[i].load()) {
            std::memcpy(g_pending[i], s.c_str(), s.size() + 1);
            g_used[i].store(true);
            return i;
        }
    }
    return -1;
}

void unregisterPending(const std::filesystem::path& p) {
    const std::string s = p.string();
    std::lock_guard<std::mutex> lock(g_register_mutex);
    for (int i = 0; i < kMaxPending; ++i)
        if (g_used[i].load() && s == g_pending[i]) g_used[i].store(false);
}

extern "C" void onInterrupt(int signal_number) {
    removePendingTempFiles();
    // 128 + signal, as shells report it.
    _exit(128 + signal_number);
}

std::string hostName() {
    char name[256] = {};
    if (gethostname(name, sizeof name - 1) != 0 || !name[0]) return "host";
    std::string host(name);
    // The tag is split at '-' from the right and must stay one path component.
    for (char& c : host)
        if (c == '/' || c == '-') c = '_';
    return host;
}

// The PID in a temporary's TAG "HOST-PID-RANDOM" when HOST is this machine, else -1.
long pidOnThisHost(const std::string& tag) {
    const size_t last = tag.rfind('-');
    if (last == std::string::npos || last == 0) return -1;
    const size_t before = tag.rfind('-', last - 1);
    if (before == std::string::npos || tag.substr(0, before) != hostName()) return -1;
    const std::string pid = tag.substr(before + 1, last - before - 1);
    if (pid.empty() || pid.size() > 9 || pid.find_first_not_of("0123456789") != std::string::npos)
        return -1;
    return std::stol(pid);
}

// The TAG of a temporary's name after ".STEM.tmp-": "TAG.EXT", or "TAG.EXT.SUFFIX" for the
// temporary a library writes beside the file it was given (libzip's zip_close does); "" when
// neither.
std::string tagOf(const std::string& rest, const std::string& ext) {
    auto endsWithExt = [&](const std::string& s) {
        return s.size() > ext.size() && s.compare(s.size() - ext.size(), ext.size(), ext) == 0;
    };
    if (endsWithExt(rest)) return rest.substr(0, rest.size() - ext.size());
    const size_t dot = rest.rfind('.');
    if (dot == std::string::npos || !endsWithExt(rest.substr(0, dot))) return "";
    return rest.substr(0, dot - ext.size());
}

}  // namespace

AtomicFile::AtomicFile(std::filesystem::path target) : target_(std::move(target)) {
    removeStaleTemporaries(target_);
    temp_ = temporaryPathFor(target_);
    registerPending(temp_);
}

std::filesystem::path temporaryPathFor(const std::filesystem::path& target) {
    std::random_device rd;
    const auto tag =
        hostName() + "-" + std::to_string(getpid()) + "-" + std::to_string(rd() % 1000000u);
    // ".NAME.tmp-TAG.ext": hidden, same folder (rename stays atomic), same extension.
    const auto dir = target.has_parent_path() ? target.parent_path() : std::filesystem::path(".");
    return dir / ("." + target.stem().string() + ".tmp-" + tag + target.extension().string());
}

int removeStaleTemporaries(const std::filesystem::path& target) {
    namespace fs = std::filesystem;
    const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
    const std::string prefix = target.stem().string() + ".tmp-";
    const std::string ext = target.extension().string();
    int removed = 0;
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator(dir, ec)) {
        const std::string name = entry.path().filename().string();
        const size_t start = name.find_first_not_of('.');
        if (start == 0 || start == std::string::npos ||
            name.compare(start, prefix.size(), prefix) != 0)
            continue;
        const long pid = pidOnThisHost(tagOf(name.substr(start + prefix.size()), ext));
        // Only a writer that is gone: kill(pid, 0) fails with ESRCH. A live one (or a reused
        // PID) keeps its file, and so does a writer on another host sharing the folder.
        if (pid <= 0 || pid == long(getpid()) || kill(pid_t(pid), 0) == 0 || errno != ESRCH)
            continue;
        std::error_code remove_ec;
        if (fs::remove_all(entry.path(), remove_ec) > 0) ++removed;
    }
    return removed;
}

AtomicFile::~AtomicFile() {
    if (!committed_) {
        std::error_code ec;
        std::filesystem::remove(temp_, ec);
    }
    unregisterPending(temp_);
}

void AtomicFile::commit() {
    std::error_code ec;
    std::filesystem::rename(temp_, target_, ec);
    if (ec) throw Error("cannot write " + target_.string() + ": " + ec.message());
    committed_ = true;
}

void writeTextAtomic(const std::filesystem::path& path, const std::string& text) {
    AtomicFile file(path);
    std::ofstream out(file.tempPath());
    out << text;
    out.close();  // a full disk may show only when the last buffer is flushed
    if (!out) throw Error("cannot write " + path.string());
    file.commit();
}

void removePendingTempFiles() noexcept {
    for (int i = 0; i < kMaxPending; ++i)
        if (g_used[i].load()) unlink(g_pending[i]);
}

void installInterruptCleanup() {
    std::signal(SIGINT, onInterrupt);
    std::signal(SIGTERM, onInterrupt);
    // Past a file-size limit (RLIMIT_FSIZE) a write then fails with EFBIG, which the writer
    // reports in one line, instead of the signal killing the process mid-file.
    std::signal(SIGXFSZ, SIG_IGN);
}

void requireOutputFolder(const std::filesystem::path& path, const char* flag) {
    const std::filesystem::path dir = path.has_parent_path() ? path.parent_path() : ".";
    if (!std::filesystem::is_directory(dir))
        throw Error(std::string(flag) + " " + path.string() + ": folder " + dir.string() +
                    " does not exist");
}

}  // namespace btf
