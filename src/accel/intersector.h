// The interface between the integrator and a geometry backend (Embree, or a naive reference).
#pragma once

#include <cstdint>
#include <span>

#include "ray.h"
#include "scene.h"

namespace rt {

// What a backend reports about itself for the stats line and --stats.
struct IntersectorStats {
  const char* backend = "";        // "embree" or "naive"
  uint64_t accelerationBytes = 0;  // what Embree holds for the built scene (0 for naive)
  // ray–primitive tests made so far (counted by the naive backend)
  uint64_t primitiveTests = 0;
};

class Intersector {
 public:
  virtual ~Intersector() = default;

  virtual IntersectorStats stats() const = 0;

  // Closest hit with t in (0, ray.tMax); false on a miss.
  virtual bool intersect(const Ray& ray, Hit& hit) const = 0;

  // A batch of coherent rays (a tile's camera rays); misses leave hits[i].kind == None.
  virtual void intersectCoherent(std::span<const Ray> rays, std::span<Hit> hits) const {
    for (size_t i = 0; i < rays.size(); ++i) {
      hits[i] = Hit{};
      intersect(rays[i], hits[i]);
    }
  }

  // A batch of rays with no coherence promised (a tile's reflected or refracted rays of one
  // depth): the answers intersect() gives each. Embree traces them as packets, whose kernels it
  // does not promise to agree with its single-ray ones bit for bit; they have on every ray the
  // tests and the repository's scenes trace (tests/wavefront_test.cpp).
  virtual void intersectBatch(std::span<const Ray> rays, std::span<Hit> hits) const {
    for (size_t i = 0; i < rays.size(); ++i) {
      hits[i] = Hit{};
      intersect(rays[i], hits[i]);
    }
  }

  // The fraction of light that passes along the ray's segment (0, tMax): 0 behind an opaque
  // surface, otherwise the product of the k_t of every translucent surface crossed.
  virtual Color transmittance(const Ray& ray) const = 0;

  // A batch of coherent shadow rays (from neighbouring camera hits toward one light).
  virtual void transmittanceCoherent(std::span<const Ray> rays, std::span<Color> out) const {
    for (size_t i = 0; i < rays.size(); ++i) out[i] = transmittance(rays[i]);
  }

  // A batch of shadow rays with no coherence promised (from a tile's hits of one depth, past the
  // camera's, toward one light): the answers transmittance() gives each (Embree: as packets, as
  // for intersectBatch).
  virtual void transmittanceBatch(std::span<const Ray> rays, std::span<Color> out) const {
    for (size_t i = 0; i < rays.size(); ++i) out[i] = transmittance(rays[i]);
  }
};

}  // namespace rt
