#include "core/atomic_file.h"

#include "core/error.h"

#include <unistd.h>

#include <atomic>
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

}  // namespace

AtomicFile::AtomicFile(std::filesystem::path target) : target_(std::move(target)) {
    std::random_device rd;
    const auto tag = std::to_string(getpid()) + "-" + std::to_string(rd() % 1000000u);
    // ".NAME.tmp-TAG.ext": hidden, same folder (rename stays atomic), same extension.
    const auto dir = target_.has_parent_path() ? target_.parent_path() : std::filesystem::path(".");
    temp_ = dir / ("." + target_.stem().string() + ".tmp-" + tag + target_.extension().string());
    registerPending(temp_);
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
}

void requireOutputFolder(const std::filesystem::path& path, const char* flag) {
    const std::filesystem::path dir = path.has_parent_path() ? path.parent_path() : ".";
    if (!std::filesystem::is_directory(dir))
        throw Error(std::string(flag) + " " + path.string() + ": folder " + dir.string() +
                    " does not exist");
}

}  // namespace btf
