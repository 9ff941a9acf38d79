#include "export/interrupt.h"

#include "core/atomic_file.h"
#include "core/error.h"

#include <unistd.h>

#include <atomic>
#include <csignal>

namespace btf {
namespace {

std::atomic<bool> g_interrupted{false};

extern "C" void onExportSignal(int signal_number) {
    if (g_interrupted.exchange(true)) {
        removePendingTempFiles();
        _exit(128 + signal_number);
    }
}

}  // namespace

void installExportInterrupt() {
    std::signal(SIGINT, onExportSignal);
    std::signal(SIGTERM, onExportSignal);
}

bool exportInterrupted() {
    return g_interrupted.load();
}

void checkExportInterrupt() {
    if (g_interrupted.load()) throw Error("interrupted");
}

}  // namespace btf
