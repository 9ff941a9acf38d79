// The bare Embree loop the tracer is measured against (bench-trace, bench-synth_target):
// logged rtcIntersect1 / rtcOccluded1 calls replayed with nothing else around them.
#pragma once

#include "core/log.h"
#include "synth/embree_device.h"
#include "synth/mesh.h"

#include <benchmark/benchmark.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <vector>

namespace btf::bench {

// Replays every log on all threads; returns the wall seconds.
inline double bareLoop(const HeightFieldMesh& mesh,
                       const std::vector<const std::vector<RecordedRay>*>& logs) {
    RTCScene rtc = mesh.scene();
    Timer timer;
    for (const auto* log : logs) {
        tbb::parallel_for(tbb::blocked_range<size_t>(0, log->size(), 4096),
                          [&](const tbb::blocked_range<size_t>& r) {
                              RTCIntersectContext context;
                              rtcInitIntersectContext(&context);
                              unsigned sink = 0;
                              for (size_t i = r.begin(); i != r.end(); ++i) {
                                  const RecordedRay& rec = (*log)[i];
                                  RTCRayHit rh;
                                  setRay(rh.ray, rec.origin, rec.direction, rec.tnear, rec.tfar);
                                  if (rec.occlusion) {
                                      rtcOccluded1(rtc, &context, &rh.ray);
                                      sink += rh.ray.tfar < 0.0f;
                                  } else {
                                      rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
                                      rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
                                      rtcIntersect1(rtc, &context, &rh);
                                      sink += rh.hit.geomID;
                                  }
                              }
                              benchmark::DoNotOptimize(sink);
                          });
    }
    return timer.seconds();
}

}  // namespace btf::bench
