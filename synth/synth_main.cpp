// btf-synth: the offline pipeline (scene -> Embree -> raw BTF -> pyramid -> PCA -> package).
#include "core/error.h"
#include "core/log.h"

#include <CLI/CLI.hpp>

#include <cstdio>

int main(int argc, char** argv) {
    CLI::App app{"btf-synth: synthesize a compressed BTF package from a scene file"};
    std::string scene_file;
    app.add_option("scene", scene_file, "scene file (JSON, version 1)")->required();
    CLI11_PARSE(app, argc, argv);
    std::fprintf(stderr, "btf-synth: not implemented yet\n");
    return 1;
}
