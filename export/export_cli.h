// btf-export's command line as a library function (export_main.cpp calls it; tests can too).
//
//   btf-export PACKAGE|RAW --format utia [--type png|exr] -o DIR|NAME.zip
//   btf-export PACKAGE|RAW --format ubo2003 [--jpeg-quality N] -o DIR|NAME.zip
//   btf-export PACKAGE|RAW --format bonn [--components K] [--precision float|half] -o NAME.btf
// Options: --threads N, --stats FILE, --log-format text|json, -q, -v.
//
// Returns the exit status: 0 on success; on failure one line "btf-export: ..." on stderr and
// 1 (a wrong value of --format, --type or --precision included; 2 for a command line CLI11
// cannot parse; 130 after Ctrl-C), and nothing written.
#pragma once

#include <string>
#include <vector>

namespace btf {

int runExport(int argc, char** argv);
int runExport(const std::vector<std::string>& args);  // the arguments after the program name

}  // namespace btf
