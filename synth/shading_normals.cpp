#include "synth/shading_normals.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>

namespace btf {

ReliefMap shadingNormalMap(const Image& height, float depth, bool tiled) {
    ReliefMap map;
    map.width = height.width;
    map.height = height.height;
    map.tiled = tiled;
    map.depth = depth;
    map.texels = Image(height.width, height.height, kReliefChannels);
    const int w = height.width, h = height.height;
    const float du = 1.0f / float(tiled ? w : w - 1), dv = 1.0f / float(tiled ? h : h - 1);
    // Row k counted from v = 0 is image row h - 1 - k.
    auto at = [&](int i, int k) {
        if (tiled) {
            i = ((i % w) + w) % w;
            k = ((k % h) + h) % h;
        } else {
            i = std::clamp(i, 0, w - 1);
            k = std::clamp(k, 0, h - 1);
        }
        return height.at(i, h - 1 - k);
    };
    auto slope = [&](int i, int k, bool along_u) {
        const int n = along_u ? w : h;
        const int c = along_u ? i : k;
        int lo = c - 1, hi = c + 1;
        if (!tiled) {
            lo = std::max(lo, 0);
            hi = std::min(hi, n - 1);
        }
        const float a = along_u ? at(lo, k) : at(i, lo);
        const float b = along_u ? at(hi, k) : at(i, hi);
        return depth * (b - a) / (float(hi - lo) * (along_u ? du : dv));  // hi > lo for n >= 2
    };
    tbb::parallel_for(tbb::blocked_range<int>(0, h), [&](const tbb::blocked_range<int>& rows) {
        for (int k = rows.begin(); k != rows.end(); ++k)
            for (int i = 0; i < w; ++i) {
                float* texel = map.texels.texel(i, h - 1 - k);
                texel[kReliefHeight] = at(i, k);
                texel[kReliefCone] = 0.0f;  // not computed: this map is for normalAt only
                texel[kReliefSlopeU] = slope(i, k, true);
                texel[kReliefSlopeV] = slope(i, k, false);
            }
    });
    return map;
}

}  // namespace btf
