// Logging and progress reporting on stderr, as text or (for farms that follow jobs) one JSON
// object per line: {"level": "info"|"warning"|"error", "message": ...} and
// {"level": "progress", "stage": ..., "done": n, "total": N, "progress": 0..1, "elapsed_s": ...,
// "eta_s": ...}, each with "scene" when a LogScope names one.
#pragma once

#include <chrono>
#include <cstdio>
#include <mutex>
#include <string>

namespace btf {

enum class LogLevel { Quiet = 0, Normal = 1, Verbose = 2 };
enum class LogFormat { Text, Json };

void setLogLevel(LogLevel level);
LogLevel logLevel();
void setLogFormat(LogFormat format);
LogFormat logFormat();

// Names the scene this thread works on for every line it logs (text: "[NAME] " before the
// line; JSON: "scene"), until the scope ends. Progress bars keep the name of the thread that
// made them, so worker threads' steps carry it too.
class LogScope {
public:
    explicit LogScope(std::string scene);
    ~LogScope();
    LogScope(const LogScope&) = delete;
    LogScope& operator=(const LogScope&) = delete;
    static const std::string& current();

private:
    std::string previous_;
};

// Silences this thread's progress bars and info lines while it lives (errors still show): for
// work whose progress is not the user's, such as a calibration.
class LogSilence {
public:
    LogSilence();
    ~LogSilence();
    LogSilence(const LogSilence&) = delete;
    LogSilence& operator=(const LogSilence&) = delete;

private:
    bool previous_;
};

// One line on stderr at every level, Quiet included: "btf-synth: ..." as text, or
// {"level": "error", ...} as JSON.
void logError(const std::string& message);
// One line on stderr, shown at Normal and Verbose levels.
void logWarning(const std::string& message);

// One line on stderr, shown at Normal and Verbose levels.
void logInfo(const std::string& message);
// One line on stderr, shown only at Verbose level.
void logVerbose(const std::string& message);

// A progress bar on stderr when it is a terminal and the format is text; plain "label: NN%"
// lines otherwise (one per 10%; JSON objects with the ETA in the JSON format). Thread-safe:
// advance() may be called from worker threads. Silent at Quiet level.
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
    void drawJson(size_t done);

    std::string label_;
    std::string scene_;
    size_t total_;
    size_t done_ = 0;
    int last_percent_ = -1;
    bool tty_;
    bool finished_ = false;
    bool silent_ = false;  // made under a LogSilence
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
