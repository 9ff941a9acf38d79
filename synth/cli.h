// btf-synth's command line as a library function: synth_main.cpp calls it, and so can tests.
//
//   btf-synth SCENE.json -o NAME.btf.exr        the whole pipeline (package stage: see cli.cpp)
//   btf-synth SCENE.json --raw-out RAW.exr      trace the raw BTF and keep it
//   btf-synth SCENE.json --from-raw RAW.exr -o NAME.btf.exr   filter + compress only
//   btf-synth SCENE.json --image VT,VP:LT,LP -o IMG.exr       one rectified image (degrees)
// Options: --set KEY=VALUE (repeatable), --seed N (= --set btf.seed=N, applied last),
// --threads N, --stats STATS.json, -q (quiet), -v (verbose).
//
// Returns the process exit status: 0 on success; on failure one line "btf-synth: ..." on
// stderr, status 1 (2 for a malformed command line), and no output file (every output is
// written under a temporary name and renamed when complete; SIGINT/SIGTERM remove the
// temporaries). --stats is written on failure too, with the error.
#pragma once

#include <string>
#include <vector>

namespace btf {

int runSynth(int argc, char** argv);
// The same with the arguments after the program name.
int runSynth(const std::vector<std::string>& args);

}  // namespace btf
