// Ctrl-C during an export: the handler only raises a flag; the loops that write files check
// it and throw, so the temporary folder and files are removed by their owners as on any
// failure (a signal handler cannot remove a folder tree safely).
#pragma once

namespace btf {

// Installs SIGINT/SIGTERM handlers that raise the flag (a second signal exits at once, 130,
// removing pending temporary files: core/atomic_file.h).
void installExportInterrupt();
bool exportInterrupted();
// Throws Error("interrupted") once the flag is up.
void checkExportInterrupt();

}  // namespace btf
