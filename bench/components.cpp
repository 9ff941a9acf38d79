// Reconstruction error against the number of components for the five thesis scenes (thesis
// table 5.4), the border modes on Stones (fig. 5.3) and the mean encodings (section 5.3.2),
// with the thesis's figures beside ours. Each scene is traced once (synth/trace.h), then
// compressed once per setting (synth/compress.h); errors are MSE over covered pixels of the
// full reconstruction against the traced images, as the thesis measures them. The surfaces
// are procedural analogues of the thesis's, not the same data, and ours are linear float
// radiance ray traced with Embree, so only the trends are comparable.
//
//   bench-components [--resolution R] [--spp N] [--height-size N] [--scenes a,b,...]
//                    [--skip-borders]
//
// Defaults: R = 64 (the thesis's), 1 spp, 512^2 height maps, all five scenes. Prints
// Markdown tables.
#include "core/log.h"
#include "core/scene.h"
#include "synth/compress.h"
#include "synth/trace.h"

#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

using namespace btf;

namespace {

// Thesis table 5.4 (MSE of Y, Cb, Cr at 4/1/1, 8/2/2, 12/3/3, 16/4/4, 20/8/8), fig. 5.3
// and section 5.3.2, as printed (shared/reference/thesis-figures.json).
struct ThesisRow {
    const char* scene;
    const char* thesis_name;
    double mse[3][5];
};
const ThesisRow kThesis[] = {
    {"stones",
     "Stones",
     {{0.00303, 0.00279, 0.00260, 0.00246, 0.00234},
      {0.00043, 0.00040, 0.00038, 0.00037, 0.00033},
      {0.00190, 0.00143, 0.00123, 0.00113, 0.00089}}},
    {"islands",
     "British Isles",
     {{0.00027, 0.00018, 0.00014, 0.00011, 0.00009},
      {0.00014, 0.00010, 0.00008, 0.00006, 0.00003},
      {0.00004, 0.00003, 0.00003, 0.00002, 0.00001}}},
    {"objects",
     "Objects",
     {{0.00176, 0.00134, 0.00110, 0.00096, 0.00086},
      {0.00010, 0.00008, 0.00006, 0.00006, 0.00004},
      {0.00006, 0.00004, 0.00004, 0.00003, 0.00002}}},
    {"text",
     "Text",
     {{0.00223, 0.00164, 0.00134, 0.00117, 0.00105}, {0, 0, 0, 0, 0}, {0, 0, 0, 0, 0}}},
    {"anisotropic",
     "Anisotropic",
     {{0.00017, 0.00010, 0.00006, 0.00004, 0.00003}, {0, 0, 0, 0, 0}, {0, 0, 0, 0, 0}}},
};
const std::array<int, 3> kPresets[5] = {{4, 1, 1}, {8, 2, 2}, {12, 3, 3}, {16, 4, 4}, {20, 8, 8}};
// fig. 5.3: NoBorder, Black, Average, 2PCA, 3PCA at 8/2/2 and 16/4/4.
const double kThesisBorders[2][5] = {{0.00497, 0.0039, 0.00388, 0.00389, 0.00389},
                                     {0.00429, 0.00331, 0.0033, 0.00329, 0.00329}};
// section 5.3.2, Stones 16/4/4: direct mean 0.003297, fitted Blinn-Phong 0.004422.
const double kThesisMean[2] = {0.003297, 0.004422};

CompressStats run(const RawBtf& raw, std::array<int, 3> components, BorderMode border, int passes,
                  MeanMode mean) {
    BtfSettings s;
    s.components = components;
    s.border = border;
    s.impute_passes = passes;
    s.mean = mean;
    CompressStats stats;
    compressBtf(raw, s, &stats);
    return stats;
}

std::string presetName(const std::array<int, 3>& p) {
    return std::to_string(p[0]) + "/" + std::to_string(p[1]) + "/" + std::to_string(p[2]);
}

}  // namespace

int main(int argc, char** argv) {
    int resolution = 64, spp = 1, height_size = 512;
    bool borders = true;
    std::vector<std::string> scenes;
    for (int i = 1; i < argc; ++i) {
        const std::string arg = argv[i];
        if (arg == "--resolution" && i + 1 < argc)
            resolution = std::atoi(argv[++i]);
        else if (arg == "--spp" && i + 1 < argc)
            spp = std::atoi(argv[++i]);
        else if (arg == "--height-size" && i + 1 < argc)
            height_size = std::atoi(argv[++i]);
        else if (arg == "--skip-borders")
            borders = false;
        else if (arg == "--scenes" && i + 1 < argc) {
            std::stringstream list(argv[++i]);
            for (std::string name; std::getline(list, name, ',');) scenes.push_back(name);
        } else {
            std::fprintf(stderr,
                         "usage: bench-components [--resolution R] [--spp N] "
                         "[--height-size N] [--scenes a,b,...] [--skip-borders]\n");
            return 2;
        }
    }
    if (scenes.empty())
        for (const ThesisRow& row : kThesis) scenes.push_back(row.scene);
    setLogLevel(LogLevel::Quiet);
    std::printf(
        "Settings: btf.resolution=%d, btf.spp=%d, height.size=%d, border average, mean "
        "direct.\n\n",
        resolution, spp, height_size);
    const std::vector<std::string> overrides = {"btf.resolution=" + std::to_string(resolution),
                                                "btf.spp=" + std::to_string(spp),
                                                "height.size=" + std::to_string(height_size)};
    struct SceneResult {
        std::string name;
        const ThesisRow* thesis = nullptr;
        double mse[3][5];
        double mean_square[3];
    };
    std::vector<SceneResult> results;
    bool have_borders = false;
    double border_mse[2][5];
    CompressStats fit;
    for (const std::string& name : scenes) {
        SceneResult result;
        result.name = name;
        for (const ThesisRow& row : kThesis)
            if (name == row.scene) result.thesis = &row;
        Timer timer;
        const Scene scene =
            loadScene(std::string(BTF_SOURCE_DIR) + "/scenes/" + name + ".json", overrides);
        const RawBtf raw = traceBtf(scene, {false, {}, nullptr});
        const double trace_seconds = timer.seconds();
        double compress_seconds = 0.0;
        for (int p = 0; p < 5; ++p) {
            const CompressStats stats =
                run(raw, kPresets[p], BorderMode::Average, 0, MeanMode::Direct);
            compress_seconds += stats.seconds_total;
            for (int c = 0; c < 3; ++c) {
                result.mse[c][p] = stats.image_mse[c];
                result.mean_square[c] = stats.image_mean_square[c];
            }
        }
        results.push_back(result);
        std::fprintf(stderr, "%s: traced in %.1f s, 5 compressions in %.1f s\n", name.c_str(),
                     trace_seconds, compress_seconds);
        if (name != "stones" || !borders) continue;
        // Border modes (fig. 5.3) and mean encodings (5.3.2) on Stones.
        const BorderMode modes[5] = {BorderMode::None, BorderMode::Black, BorderMode::Average,
                                     BorderMode::Impute, BorderMode::Impute};
        const int passes[5] = {0, 0, 0, 2, 3};
        for (int preset = 0; preset < 2; ++preset)
            for (int m = 0; m < 5; ++m)
                border_mse[preset][m] =
                    run(raw, kPresets[preset == 0 ? 1 : 3], modes[m], passes[m], MeanMode::Direct)
                        .rgb_mse;
        fit = run(raw, kPresets[3], BorderMode::Average, 0, MeanMode::Fit);
        have_borders = true;
    }

    std::printf(
        "MSE of the reconstructed Y, Cb, Cr images by components (thesis table 5.4):"
        "\n\n| surface | channel |");
    for (const auto& p : kPresets) std::printf(" %s ours (thesis) |", presetName(p).c_str());
    std::printf("\n|---|---|---|---|---|---|---|\n");
    const char* channels[3] = {"Y", "Cb", "Cr"};
    for (const SceneResult& r : results)
        for (int c = 0; c < 3; ++c) {
            std::printf("| %s | %s |",
                        c > 0 ? "" : (r.thesis ? r.thesis->thesis_name : r.name.c_str()),
                        channels[c]);
            for (int p = 0; p < 5; ++p) {
                if (r.thesis)
                    std::printf(" %.5f (%.5f) |", r.mse[c][p], r.thesis->mse[c][p]);
                else
                    std::printf(" %.5f |", r.mse[c][p]);
            }
            std::printf("\n");
        }
    std::printf(
        "\nScale of the data: mean square of the traced images over covered pixels "
        "(linear radiance, unclipped; the thesis's images were 8-bit in [0, 1]):\n\n"
        "| surface | Y | Cb | Cr |\n|---|---|---|---|\n");
    for (const SceneResult& r : results)
        std::printf("| %s | %.5f | %.5f | %.5f |\n",
                    r.thesis ? r.thesis->thesis_name : r.name.c_str(), r.mean_square[0],
                    r.mean_square[1], r.mean_square[2]);
    if (have_borders) {
        const char* mode_names[5] = {"none (NoBorder)", "black", "average", "impute-2 (2PCA)",
                                     "impute-3 (3PCA)"};
        std::printf("\nStones, RGB MSE by border mode (thesis fig. 5.3):\n\n");
        std::printf("| border | 8/2/2 ours (thesis) | 16/4/4 ours (thesis) |\n|---|---|---|\n");
        for (int m = 0; m < 5; ++m)
            std::printf("| %s | %.5f (%.5f) | %.5f (%.5f) |\n", mode_names[m], border_mse[0][m],
                        kThesisBorders[0][m], border_mse[1][m], kThesisBorders[1][m]);
        std::printf("\nStones, RGB MSE by mean encoding at 16/4/4 (thesis 5.3.2):\n\n");
        std::printf("| mean | ours | thesis |\n|---|---|---|\n");
        std::printf("| direct | %.6f | %.6f |\n", fit.rgb_mse, kThesisMean[0]);
        std::printf("| fitted Blinn-Phong | %.6f | %.6f |\n", *fit.rgb_mse_fitted, kThesisMean[1]);
        std::printf(
            "\nBlinn-Phong fit of the Stones mean ABRDF: MSE Y %.3g, Cb %.3g, Cr %.3g "
            "(LM stopped on %s after %d evaluations)\n\n",
            (*fit.fit_mse)[0], (*fit.fit_mse)[1], (*fit.fit_mse)[2], fit.fit_status.c_str(),
            fit.fit_evaluations);
    }
    return 0;
}
