#include "core/log.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>

namespace btf {
namespace {
std::atomic<int> g_level{int(LogLevel::Normal)};
}

void setLogLevel(LogLevel level) {
    g_level.store(int(level));
}
LogLevel logLevel() {
    return LogLevel(g_level.load());
}

void logInfo(const std::string& message) {
    if (g_level.load() >= int(LogLevel::Normal)) std::fprintf(stderr, "%s\n", message.c_str());
}

void logVerbose(const std::string& message) {
    if (g_level.load() >= int(LogLevel::Verbose)) std::fprintf(stderr, "%s\n", message.c_str());
}

Progress::Progress(std::string label, size_t total)
    : label_(std::move(label)),
      total_(std::max<size_t>(total, 1)),
      tty_(isatty(STDERR_FILENO) != 0),
      start_(std::chrono::steady_clock::now()) {
    std::lock_guard<std::mutex> lock(mutex_);
    draw(0);
}

Progress::~Progress() {
    finish();
}

void Progress::advance(size_t steps) {
    std::lock_guard<std::mutex> lock(mutex_);
    done_ = std::min(total_, done_ + steps);
    draw(done_);
}

void Progress::finish() {
    std::lock_guard<std::mutex> lock(mutex_);
    if (finished_) return;
    draw(total_);
    if (tty_ && logLevel() != LogLevel::Quiet) std::fputc('\n', stderr);
    finished_ = true;
}

void Progress::draw(size_t done) {
    if (logLevel() == LogLevel::Quiet || finished_) return;
    const int percent = int(100 * done / total_);
    if (tty_) {
        if (percent == last_percent_ && done != total_) return;
        constexpr int kWidth = 40;
        const int filled = int(kWidth * done / total_);
        const double elapsed =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
        std::fprintf(stderr, "\r%s [%.*s%*s] %3d%% %zu/%zu %.1fs", label_.c_str(), filled,
                     "########################################", kWidth - filled, "", percent, done,
                     total_, elapsed);
        std::fflush(stderr);
    } else {
        // Plain lines every 10% so logs stay short.
        const int decile = percent / 10 * 10;
        if (decile == last_percent_) return;
        std::fprintf(stderr, "%s: %d%%\n", label_.c_str(), decile);
        last_percent_ = decile;
        return;
    }
    last_percent_ = percent;
}

}  // namespace btf
