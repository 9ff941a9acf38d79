// Logging and progress reporting on stderr.
#pragma once

#include <chrono>
#include <cstdio>
#include <mutex>
#include <string>

namespace btf {

enum class LogLevel { Quiet = 0, Normal = 1, Verbose = 2 };

void setLogLevel(LogLevel level);
LogLevel logLevel();

// One line on stderr, shown at Normal and Verbose levels.
void logInfo(const std::string& message);
// One line on stderr, shown only at Verbose level.
void logVerbose(const std::string& message);

// A progress bar on stderr when it is a terminal; plain "label: NN%" lines otherwise (one per
// 10%). Thread-safe: advance() may be called from worker threads. Silent at Quiet level.
class Progress {
public:
    Progress(std::string label, size_t total);
    ~Progress();  // finishes the bar
    Progress(const Progress&) = delete;
    Progress& operator=(const Progress&) = delete;

    void advance(size_t steps = 1);
    void finish();

private:
    void draw(size_t done);

    std::string label_;
    size_t total_;
    size_t done_ = 0;
    int last_percent_ = -1;
    bool tty_;
    bool finished_ = false;
    std::mutex mutex_;
    std::chrono::steady_clock::time_point start_;
};

// Wall-clock stopwatch in seconds.
class Timer {
public:
    Timer() : start_(std::chrono::steady_clock::now()) {}
    double seconds() const {
        return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    }
    void reset() { start_ = std::chrono::steady_clock::now(); }

private:
    std::chrono::steady_clock::time_point start_;
};

}  // namespace btf
