// The Embree 3 backend. All of Embree stays in embree_intersector.cpp; nothing here names it.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "analytic_shapes.h"
#include "intersector.h"

namespace rt {

enum class BuildQuality { Low, Medium, High };
inline constexpr EnumName<BuildQuality> kBuildQualityNames[] = {
    {"low", BuildQuality::Low}, {"medium", BuildQuality::Medium}, {"high", BuildQuality::High}};

struct EmbreeOptions {
  BuildQuality quality = BuildQuality::Medium;  // medium is deterministic on several threads
  // RTC_SCENE_FLAG_ROBUST: no leak through shared edges in any vertex layout (stability case S1),
  // for about 0-3% of a whole render on the benchmark scenes; false is Embree's faster default.
  bool robust = true;
  // Coherent batches (camera rays, their shadow rays) go as 16-wide packets (rtcIntersect16,
  // rtcOccluded16); off, every ray is traced alone (rtcIntersect1, rtcOccluded1).
  bool packets = true;
  // Threads for Embree's BVH build ("threads=N" in the device config, as `rt render --threads N`
  // sets it beside its oneTBB limit); 0 leaves it to Embree.
  int threads = 0;
  // The widest instruction set Embree may pick ("max_isa=" in the device config: sse2, sse4.2,
  // avx, avx2, avx512); empty leaves it to Embree. Tests run AVX2's 8-wide kernels with it.
  std::string maxIsa;
  // From this many mesh instances on, they are placed as one user geometry of 48 bytes per
  // placement beside Embree's BVH (108) instead of as Embree's own instances (386 bytes, 0.87 s
  // per million to create and commit); below it Embree's instances trace 1.3-1.5x faster.
  size_t instanceArrayFrom = size_t(1) << 14;
  // A kind of analytic shape (spheres, cylinders, boxes) with at most this many in the scene is
  // tested in a loop beside the BVH, as the planes are, instead of as Embree user geometry
  // (packets meet the spheres eight rays at a time, as Embree's sphere callbacks do). By
  // measurement (bench/results/shape_loop.md): a lone sphere renders in 0.96 of the time, two
  // spread apart already in 1.06-1.07, as Embree's BVH skips the spheres a ray passes far from
  // (whitted.json's three, close together: 0.99-1.00).
  size_t analyticLoopUpTo = 1;
};

class EmbreeIntersector final : public Intersector {
 public:
  // Builds the BVH over the scene's analytic shapes, baked meshes and mesh instances (each
  // instanced mesh built once, in a scene of its own); planes are tested beside it. `forms` are the
  // quadratics of the sphere and cylinder user geometry. The scene must outlive the intersector.
  // Throws std::runtime_error with Embree's message.
  explicit EmbreeIntersector(const Scene& scene, const EmbreeOptions& options = {},
                             const QuadraticForms& forms = {});
  ~EmbreeIntersector() override;
  EmbreeIntersector(const EmbreeIntersector&) = delete;
  EmbreeIntersector& operator=(const EmbreeIntersector&) = delete;

  IntersectorStats stats() const override;
  bool intersect(const Ray& ray, Hit& hit) const override;
  void intersectCoherent(std::span<const Ray> rays, std::span<Hit> hits) const override;
  Color transmittance(const Ray& ray) const override;
  void transmittanceCoherent(std::span<const Ray> rays, std::span<Color> out) const override;
  void intersectBatch(std::span<const Ray> rays, std::span<Hit> hits) const override;
  void transmittanceBatch(std::span<const Ray> rays, std::span<Color> out) const override;

  // The committed RTCScene (as void*, so that this header names no Embree type), for benchmarks
  // that trace the same rays through bare Embree calls. It holds what the BVH holds: not the
  // planes, nor the analytic shapes of a kind few enough to be looped (analyticLoopUpTo), which
  // are tested beside it.
  void* nativeScene() const;

  // Bytes Embree's device held once the scene was built (BVHs, instance data, its own copies;
  // not the scene's vertex and index arrays, which it shares), by its memory monitor.
  uint64_t memoryBytes() const;
  // Triangles handed to Embree: an instanced mesh counts once however often it is placed.
  uint64_t storedTriangles() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rt
