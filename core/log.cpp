#include "core/log.h"

#include <unistd.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <atomic>

namespace btf {
namespace {
std::atomic<int> g_level{int(LogLevel::Normal)};
std::atomic<int> g_format{int(LogFormat::Text)};
thread_local std::string t_scene;
thread_local bool t_silent = false;

// Lines from several scenes' threads must not interleave mid-line.
std::mutex g_write_mutex;

void writeLine(const std::string& line) {
    std::lock_guard<std::mutex> lock(g_write_mutex);
    std::fprintf(stderr, "%s\n", line.c_str());
    std::fflush(stderr);
}

void logLine(const char* level, const std::string& message, const std::string& scene) {
    if (logFormat() == LogFormat::Json) {
        nlohmann::json line = {{"level", level}, {"message", message}};
        if (!scene.empty()) line["scene"] = scene;
        // Replace, not throw, on bytes that are not UTF-8 (a path in a message).
        writeLine(line.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
    } else {
        writeLine(scene.empty() ? message : "[" + scene + "] " + message);
    }
}

}  // namespace

void setLogLevel(LogLevel level) {
    g_level.store(int(level));
}
LogLevel logLevel() {
    return LogLevel(g_level.load());
}
void setLogFormat(LogFormat format) {
    g_format.store(int(format));
}
LogFormat logFormat() {
    return LogFormat(g_format.load());
}

LogScope::LogScope(std::string scene) : previous_(std::move(t_scene)) {
    t_scene = std::move(scene);
}
LogScope::~LogScope() {
    t_scene = std::move(previous_);
}
const std::string& LogScope::current() {
    return t_scene;
}

LogSilence::LogSilence() : previous_(t_silent) {
    t_silent = true;
}
LogSilence::~LogSilence() {
    t_silent = previous_;
}

void logError(const std::string& message) {
    logLine("error", message, t_scene);
}

void logWarning(const std::string& message) {
    if (g_level.load() >= int(LogLevel::Normal) && !t_silent) logLine("warning", message, t_scene);
}

void logInfo(const std::string& message) {
    if (g_level.load() >= int(LogLevel::Normal) && !t_silent) logLine("info", message, t_scene);
}

void logVerbose(const std::string& message) {
    if (g_level.load() >= int(LogLevel::Verbose) && !t_silent) logLine("info", message, t_scene);
}

Progress::Progress(std::string label, size_t total)
    : label_(std::move(label)),
      scene_(t_scene),
      total_(std::max<size_t>(total, 1)),
      tty_(isatty(STDERR_FILENO) != 0 && logFormat() == LogFormat::Text && t_scene.empty()),
      start_(std::chrono::steady_clock::now()) {
    silent_ = t_silent;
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
    if (tty_ && logLevel() != LogLevel::Quiet && !silent_) std::fputc('\n', stderr);
    finished_ = true;
}

void Progress::drawJson(size_t done) {
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    const double fraction = double(done) / double(total_);
    nlohmann::json line = {{"level", "progress"}, {"stage", label_},      {"done", done},
                           {"total", total_},     {"progress", fraction}, {"elapsed_s", elapsed}};
    // The ETA assumes the remaining steps cost what the finished ones did on average.
    line["eta_s"] = done > 0 ? nlohmann::json(elapsed * (1.0 - fraction) / fraction) : nullptr;
    if (!scene_.empty()) line["scene"] = scene_;
    writeLine(line.dump());
}

void Progress::draw(size_t done) {
    if (logLevel() == LogLevel::Quiet || finished_ || silent_) return;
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
        last_percent_ = decile;
        if (logFormat() == LogFormat::Json)
            drawJson(done);
        else
            writeLine((scene_.empty() ? "" : "[" + scene_ + "] ") + label_ + ": " +
                      std::to_string(decile) + "%");
        return;
    }
    last_percent_ = percent;
}

}  // namespace btf
