// This process's resident memory, as the stats report it.
//
// The peak is the kernel's high-water mark of this program's own address space (VmHWM in
// /proc/self/status), not getrusage's ru_maxrss: exec records the parent's high-water mark
// into ru_maxrss when it replaces the forked copy, so a btf-synth started by a large process
// (a benchmark, a batch driver) would report that process's size as its own peak.
#pragma once

#include <cstdint>

namespace btf {

// Peak resident bytes since this program started (ru_maxrss where /proc is unavailable).
uint64_t peakResidentBytes();

// Resident bytes now (/proc/self/statm); 0 where unavailable.
uint64_t currentResidentBytes();

}  // namespace btf
