// The naive O(N·R) backend: every ray against every primitive, no bounding volumes, no culling.
// The baseline accelerated traversal is measured against, and in double precision with the
// watertight and stable tests, the accuracy reference.
#pragma once

#include <atomic>
#include <cstdint>
#include <vector>

#include "analytic_shapes.h"
#include "intersector.h"
#include "triangle_tests.h"

namespace rt {

enum class Precision { Float, Double };
inline constexpr EnumName<Precision> kPrecisionNames[] = {{"float", Precision::Float},
                                                          {"double", Precision::Double}};

struct NaiveOptions {
  TriangleTest triangleTest = TriangleTest::Watertight;
  Precision precision = Precision::Float;
};

class NaiveIntersector final : public Intersector {
 public:
  // The scene must outlive the intersector. Mesh instances are flattened here: each placement
  // gets world-space float vertices and is then tested exactly like a baked mesh. `forms`: the
  // sphere's and the cylinder side's quadratics.
  NaiveIntersector(const Scene& scene, const NaiveOptions& options = {},
                   const QuadraticForms& forms = {});

  IntersectorStats stats() const override { return {"naive", 0, primitiveTests()}; }
  bool intersect(const Ray& ray, Hit& hit) const override;
  Color transmittance(const Ray& ray) const override;

  // Primitives every closest-hit query tests: analytic shapes, planes and triangles as placed
  // (an instanced mesh once per instance).
  uint64_t primitiveCount() const { return primitives_; }
  // Ray–primitive tests made so far, over all threads.
  uint64_t primitiveTests() const;

 private:
  template <class T>
  bool closest(const Ray& ray, Hit& hit) const;
  template <class T>
  Color shadow(const Ray& ray) const;

  // One instance's vertices in world space, rounded to float; its triangles are its mesh's.
  struct PlacedInstance {
    uint32_t instance = 0;
    std::vector<glm::vec3> positions;
  };

  const Scene& scene_;
  NaiveOptions options_;
  QuadraticForms forms_;
  std::vector<PlacedInstance> placed_;
  uint64_t primitives_ = 0;
  void countTests(uint64_t n) const;

  // One counter per thread slot, each on its own cache line: a shared counter bounced between
  // cores once per ray made two threads slower than one on small scenes.
  struct alignas(64) Counter {
    std::atomic<uint64_t> value{0};
  };
  static constexpr int kCounterSlots = 64;
  mutable Counter tests_[kCounterSlots];
};

}  // namespace rt
