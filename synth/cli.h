// btf-synth's command line as a library function: synth_main.cpp calls it, and so can tests.
//
//   btf-synth SCENE.json -o NAME.btf.exr        the whole pipeline (package stage: see cli.cpp)
//   btf-synth SCENE.json --raw-out RAW.exr      trace the raw BTF and keep it
//   btf-synth SCENE.json --from-raw RAW.exr -o NAME.btf.exr   filter + compress only
//   btf-synth SCENE.json --image VT,VP:LT,LP -o IMG.exr       one rectified image (degrees)
//   btf-synth SCENE.json --views I/N --raw-out PART.exr       slice I of N of the views
//   btf-synth merge SCENE.json PART.exr... -o NAME.btf.exr    the slices, then stage 2
//   btf-synth batch SCENE.json... -o DIR                      many scenes (synth/batch.h)
//   btf-synth --from-images PATH [--height FILE] -o NAME.btf.exr   a measured image set
//                                                             (synth/import.h), then stage 2
// Options: --set KEY=VALUE (repeatable), --seed N (= --set btf.seed=N, applied last),
// --threads N, --stats STATS.json, --dry-run, --max-memory BYTES, --log-format text|json,
// -q (quiet), -v (verbose).
//
// Returns the process exit status: 0 on success; on failure one line "btf-synth: ..." on
// stderr, status 1 (2 for a malformed command line), and no output file (every output is
// written under a temporary name and renamed when complete; SIGINT/SIGTERM remove the
// temporaries). --stats is written on failure too, with the error.
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace btf {

int runSynth(int argc, char** argv);
// The same with the arguments after the program name.
int runSynth(const std::vector<std::string>& args);

// One scene's command, parsed.
struct SynthArguments {
    std::string scene;
    std::string output;
    std::string raw_out;
    std::string from_raw;
    std::string from_images;  // --from-images: a folder or zip of measured images
    std::string height;       // --height: the imported surface's height map
    std::string image;
    std::string views;               // --views I/N
    std::vector<std::string> parts;  // merge: the partial raw BTFs
    std::vector<std::string> sets;
    std::optional<uint64_t> seed;
    int threads = 0;
    std::string stats;
    std::string max_memory;  // --max-memory, "" = the memory available
    std::string log_format = "text";
    bool dry_run = false;
    bool quiet = false;
    bool verbose = false;
};

// Runs one scene's command in this process without touching the process-wide settings
// (threads, log level and format: the caller's) and without printing its error: returns the
// --stats object ("error" null or the message; "stats_error" when --stats could not be
// written). Used by btf-synth batch for each scene.
nlohmann::json runScene(const SynthArguments& arguments);

}  // namespace btf
