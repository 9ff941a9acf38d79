// Values the runtime, the shaders and the synthesizer must agree on, written once. GLSL
// includes this file; C++ includes it through core/shared_glsl.h (inside namespace
// btf::glsl, see shaders/prelude.glsl).
#ifndef BTF_SHARED_CONSTANTS_GLSL
#define BTF_SHARED_CONSTANTS_GLSL

#include "prelude.glsl"

// Size of the default (thesis) direction set (core/directions.h). A package's set is data
// (btf:directions): its eigen and mean maps are blocks of n x n texels for its n directions.
BTF_CONST int kDirectionCount = 81;
// Bounds of any direction set: the index map holds indices as 8-bit codes, and the shaders'
// DirectionRings (directions.glsl) hold at most kMaxDirectionRings theta rings.
BTF_CONST int kMaxDirections = 256;
BTF_CONST int kMaxDirectionRings = 16;

// Bits of the frame flags, FrameUniforms::models.z (runtime/surface_pass.h, the Frame block
// of relief_common.glsl).
BTF_CONST int kFlagTiled = 1;
BTF_CONST int kFlagShadows = 2;
BTF_CONST int kFlagFlat = 4;
BTF_CONST int kFlagForcedLod = 8;
BTF_CONST int kFlagShowLod = 16;
BTF_CONST int kFlagLinearWeights = 32;
BTF_CONST int kFlagMipmap = 64;  // TextureFilter::Mipmap

// Uniform-block bindings: the Frame block of relief_common.glsl (FrameUniforms,
// runtime/surface_pass.h), Btf of btf_common.glsl (BtfUniforms, runtime/btf_renderer.h),
// Curved of curved_common.glsl (CurvedUniforms, runtime/curved_renderer.h).
BTF_CONST int kFrameBlockBinding = 0;
BTF_CONST int kBtfBlockBinding = 1;
BTF_CONST int kCurvedBlockBinding = 2;
// The EnvironmentLight block of environment_block.glsl (EnvironmentUniforms,
// runtime/environment.h).
BTF_CONST int kEnvironmentBlockBinding = 3;

// Most pyramid levels a package's BTF may have: the length of the Btf block's level_tile.
BTF_CONST int kMaxBtfLevels = 16;

// How far a secondary ray starts off its surface point, in volume units, for a volume of
// thickness `depth` (relative to the side of the unit square). Hit points carry float
// rounding of coordinates up to 1 + depth (about 1e-7 relative): 2e-5 (1 + depth) clears
// that by two orders while staying far below a texel of any height field up to 4096 samples.
BTF_INLINE float rayLift(float depth) {
    return 2e-5f * (1.0f + depth);
}

#endif  // BTF_SHARED_CONSTANTS_GLSL
