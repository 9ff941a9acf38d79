// btf-synth: the offline pipeline (scene -> Embree -> raw BTF -> pyramid -> PCA -> package).
// The command line lives in synth/cli.cpp so tests can run it in-process.
#include "synth/cli.h"

int main(int argc, char** argv) {
    return btf::runSynth(argc, argv);
}
