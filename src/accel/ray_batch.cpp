#include "ray_batch.h"

#include <algorithm>
#include <array>
#include <limits>

#include "surface_interaction.h"

namespace rt {

namespace {

void write(const Scene& scene, const Ray& ray, const Hit& hit, float shift, size_t i,
           const BatchHits& out) {
  if (!hit.found()) {
    out.t[i] = std::numeric_limits<float>::infinity();
    out.geometry[i] = out.primitive[i] = kNoId;
    out.uv[2 * i] = out.uv[2 * i + 1] = 0.0f;
    out.normal[3 * i] = out.normal[3 * i + 1] = out.normal[3 * i + 2] = 0.0f;
    return;
  }
  const SurfaceInteraction si = surfaceInteraction(scene, ray, hit);
  out.t[i] = hit.t + shift;
  out.geometry[i] = si.objectId;
  out.primitive[i] = hit.prim;
  out.uv[2 * i] = hit.u;
  out.uv[2 * i + 1] = hit.v;
  for (size_t c = 0; c < 3; ++c) out.normal[3 * i + c] = si.ng[int(c)];
}

}  // namespace

void intersectBatch(const Scene& scene, const Intersector& intersector, std::span<const Ray> rays,
                    size_t first, const float* shift, const BatchHits& out, bool coherent) {
  constexpr size_t kLanes = 16;
  std::array<Hit, kLanes> hits;
  for (size_t at = 0; at < rays.size(); at += kLanes) {
    const size_t n = std::min(kLanes, rays.size() - at);
    const auto batch = rays.subspan(at, n);
    if (coherent) {
      intersector.intersectCoherent(batch, std::span(hits).first(n));
    } else {
      for (size_t i = 0; i < n; ++i) {
        hits[i] = Hit{};
        intersector.intersect(batch[i], hits[i]);
      }
    }
    for (size_t i = 0; i < n; ++i) {
      const size_t k = first + at + i;
      write(scene, batch[i], hits[i], shift ? shift[k] : 0.0f, k, out);
    }
  }
}

}  // namespace rt
