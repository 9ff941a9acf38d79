// The enumerated settings the stages pass along: the scene's lighting models, border and mean
// handling and base shape (core/scene.h), and what a runtime frame renders
// (runtime/render_settings.h). Their spelled names live in core/names.h.
#pragma once

namespace btf {

// Numbered as the shaders number the lighting models (core/lighting.h static_asserts it).
enum class DiffuseModel { None = 0, Lambert = 1, OrenNayar = 2 };
enum class SpecularModel { None = 0, BlinnPhong = 1, CookTorrance = 2 };
enum class BorderMode { None, Black, Average, Impute };
enum class MeanMode { Direct, Fit };

// How a package stores its parts (core/package.h): 32-bit float throughout, or compact
// (16-bit eigen-ABRDFs, weights and heights, 8-bit colour maps where they are LDR).
enum class PackageStorage { Float, Compact };

// Which base surface the height field is laid on (core/base_surface.h).
enum class BaseShape { Plane, Torus, Sphere };

// Thesis chapter 4: relief mapping (3.1.2), the BTF (4.1) or the LoD mix of both (4.2).
enum class RenderMode { Relief, Btf, Mixed };

// Direction interpolation of the BTF (thesis 4.1.4, algorithm 4): nearest view and light;
// the mean interpolated over the 3 x 3 nearest pairs, levels nearest ("mean-only"); mean and
// levels over all 9 pairs ("full"); the fitted Blinn-Phong mean at the exact directions,
// levels nearest ("fit", needs a package with btf:mean = fit).
enum class Interpolation { Nearest, Mean, Full, Fit };

// How the weight map is read between its texels. Nearest: each level's texel holding the
// pixel, which is how the pyramid's levels add up (coarser levels nearest-upsampled,
// core/package.h reconstructImage). Linear: bilinear within each level's tile (smoother
// close-ups; not the package's own reconstruction, so only for viewing).
enum class WeightFilter { Nearest, Linear };

// How the relief renderer reads Ta / Td / Ts. None: bilinear at the hit from the finest
// texels, as the synthesizer does (core/scene.h Texture::sample). Mipmap: ordinary trilinear
// mipmapping at the hit, the mip level chosen from the pixel's footprint on the horizontal
// plane through the ray's entry into the volume (relief_common.glsl sampleColour). Either way
// only the colours are filtered: shadows, occlusion and normals stay one ray per pixel,
// which is what the BTF's prefiltering adds (thesis 5.1).
enum class TextureFilter { None, Mipmap };

}  // namespace btf
