// Which share of the work this process does: a slice I/N of the 81 views (--views I/N) and,
// in a batch, the task I of N of a job array (--task I/N, or the scheduler's environment), so
// the same command runs unchanged under Slurm, a Kubernetes indexed job or by hand.
#pragma once

#include "core/directions.h"

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace btf {

// "I/N", 0 <= I < N. count 0 means "unknown": task I does item I alone.
struct Share {
    int index = 0;
    int count = 1;
    std::string source;  // where it came from, for messages: "--task", "SLURM_ARRAY_TASK_ID", ...
};

// Parses "I/N" (0 <= I < N <= max_count). Throws Error "FLAG: ..." otherwise.
Share parseShare(const std::string& text, const char* flag, int max_count);

// The views of slice I of N: I, I + N, I + 2N, ... below `count` (the direction set's size).
// Strided rather than in blocks so every slice holds views of every ring (grazing views cost
// more shadow rays).
std::vector<int> sliceViews(const Share& slice, int count = kDirectionCount);

// --task when given, else SLURM_ARRAY_TASK_ID - SLURM_ARRAY_TASK_MIN of SLURM_ARRAY_TASK_COUNT,
// else JOB_COMPLETION_INDEX (count unknown); nothing when none is set. Throws Error on a
// malformed value.
std::optional<Share> taskShare(const std::string& flag_value);

// The items of `items` that task `task` does: index, index + count, ... (count 0: index alone).
std::vector<size_t> taskItems(const Share& task, size_t items);

}  // namespace btf
