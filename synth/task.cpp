#include "synth/task.h"

#include "core/directions.h"
#include "core/error.h"

#include <cstdlib>

namespace btf {
namespace {

// A whole non-negative decimal number, or -1.
long wholeNumber(const std::string& text) {
    if (text.empty() || text.size() > 9 ||
        text.find_first_not_of("0123456789") != std::string::npos)
        return -1;
    return std::strtol(text.c_str(), nullptr, 10);
}

long environmentNumber(const char* name) {
    const char* value = std::getenv(name);
    if (!value) return -1;
    const long n = wholeNumber(value);
    if (n < 0) throw Error(std::string(name) + " is \"" + value + "\", not a whole number");
    return n;
}

}  // namespace

Share parseShare(const std::string& text, const char* flag, int max_count) {
    const size_t slash = text.find('/');
    const long i = slash == std::string::npos ? -1 : wholeNumber(text.substr(0, slash));
    const long n = slash == std::string::npos ? -1 : wholeNumber(text.substr(slash + 1));
    if (i < 0 || n < 1 || i >= n || n > max_count)
        throw Error(std::string(flag) + ": expected I/N with 0 <= I < N <= " +
                    std::to_string(max_count) + ", got '" + text + "'");
    return {int(i), int(n), flag};
}

std::vector<int> sliceViews(const Share& slice, int count) {
    std::vector<int> views;
    for (int v = slice.index; v < count; v += slice.count) views.push_back(v);
    return views;
}

std::optional<Share> taskShare(const std::string& flag_value) {
    constexpr int kMaxTasks = 1 << 24;
    if (!flag_value.empty()) return parseShare(flag_value, "--task", kMaxTasks);
    const long slurm_id = environmentNumber("SLURM_ARRAY_TASK_ID");
    if (slurm_id >= 0) {
        const long first = std::max(0L, environmentNumber("SLURM_ARRAY_TASK_MIN"));
        const long count = environmentNumber("SLURM_ARRAY_TASK_COUNT");
        if (slurm_id < first || (count >= 0 && slurm_id - first >= count))
            throw Error("SLURM_ARRAY_TASK_ID " + std::to_string(slurm_id) +
                        " lies outside the array (SLURM_ARRAY_TASK_MIN " + std::to_string(first) +
                        ", SLURM_ARRAY_TASK_COUNT " + std::to_string(count) + ")");
        return Share{int(slurm_id - first), count < 0 ? 0 : int(count), "SLURM_ARRAY_TASK_ID"};
    }
    const long k8s = environmentNumber("JOB_COMPLETION_INDEX");
    if (k8s >= 0) return Share{int(k8s), 0, "JOB_COMPLETION_INDEX"};
    return std::nullopt;
}

std::vector<size_t> taskItems(const Share& task, size_t items) {
    std::vector<size_t> mine;
    if (task.count == 0) {
        if (size_t(task.index) < items) mine.push_back(size_t(task.index));
        return mine;
    }
    for (size_t i = size_t(task.index); i < items; i += size_t(task.count)) mine.push_back(i);
    return mine;
}

}  // namespace btf
