// rt_instancing_bare: what bare Embree spends per placement of one mesh, the figures
// bench/instancing.py sets rt's beside.
//
//   rt_instancing_bare N native|array [--threads T]
//
// A 100,352-triangle grid mesh (224 × 224 quads) is built in a scene of its own, untimed; then N
// placements of it on a cubic grid, timed:
//   native  N RTC_GEOMETRY_TYPE_INSTANCE geometries (rtcNewGeometry, rtcSetGeometryInstancedScene,
//           rtcSetGeometryTransform, rtcCommitGeometry, rtcAttachGeometry), then rtcCommitScene
//   array   one RTC_GEOMETRY_TYPE_USER geometry of N primitives whose bounds callback reads a
//           float translation per placement (12 bytes, counted), then rtcCommitScene
// Both scenes at medium build quality. Prints "create S", "commit S", "held_bytes B" (VmRSS after
// the commit above VmRSS before the placements) and "peak_bytes B" (VmHWM above the same
// baseline) as key-value lines.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <embree3/rtcore.h>

#include "bench_report.h"

namespace {

struct Grid {
  std::vector<float> positions;  // with the spare float Embree's 16-byte loads need
  std::vector<unsigned> triangles;
};

Grid gridMesh(int k) {
  Grid g;
  for (int i = 0; i <= k; ++i)
    for (int j = 0; j <= k; ++j) {
      g.positions.push_back(float(i) / float(k));
      g.positions.push_back(float(j) / float(k));
      g.positions.push_back(0.1f * std::sin(0.1f * float(i) + 0.2f * float(j)));
    }
  g.positions.push_back(0.0f);
  for (int i = 0; i < k; ++i)
    for (int j = 0; j < k; ++j) {
      const unsigned a = unsigned(i * (k + 1) + j), b = a + 1, c = a + unsigned(k) + 1, d = c + 1;
      g.triangles.insert(g.triangles.end(), {a, b, d, a, d, c});
    }
  return g;
}

std::vector<float> translations;  // three per placement, for the array's bounds callback

void arrayBounds(const RTCBoundsFunctionArguments* args) {
  const float* t = &translations[3 * size_t(args->primID)];
  *args->bounds_o = RTCBounds{t[0], t[1], t[2] - 0.1f, 0.0f, t[0] + 1, t[1] + 1, t[2] + 0.1f, 0.0f};
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: rt_instancing_bare N native|array [--threads T]\n");
    return 2;
  }
  const long n = std::atol(argv[1]);
  const std::string mode = argv[2];
  const std::string config =
      (argc >= 5 && std::string(argv[3]) == "--threads" ? "threads=" + std::string(argv[4]) + ","
                                                        : std::string()) +
      "verbose=0";
  RTCDevice device = rtcNewDevice(config.c_str());
  const Grid grid = gridMesh(224);
  RTCScene mesh = rtcNewScene(device);
  RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
  rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, grid.positions.data(),
                             0, 12, (grid.positions.size() - 1) / 3);
  rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, grid.triangles.data(),
                             0, 12, grid.triangles.size() / 3);
  rtcCommitGeometry(g);
  rtcAttachGeometry(mesh, g);
  rtcReleaseGeometry(g);
  rtcCommitScene(mesh);

  bench::resetPeak();  // VmHWM from here
  const long long before = bench::statusBytes("VmRSS");
  const auto start = bench::Clock::now();
  const long k = long(std::ceil(std::cbrt(double(n))));
  RTCScene top = rtcNewScene(device);
  rtcSetSceneBuildQuality(top, RTC_BUILD_QUALITY_MEDIUM);
  if (mode == "native") {
    for (long i = 0; i < n; ++i) {
      RTCGeometry inst = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_INSTANCE);
      rtcSetGeometryInstancedScene(inst, mesh);
      const float xfm[12] = {1,
                             0,
                             0,
                             0,
                             1,
                             0,
                             0,
                             0,
                             1,
                             float(3 * (i % k)),
                             float(3 * ((i / k) % k)),
                             float(3 * (i / k / k))};
      rtcSetGeometryTransform(inst, 0, RTC_FORMAT_FLOAT3X4_COLUMN_MAJOR, xfm);
      rtcCommitGeometry(inst);
      rtcAttachGeometry(top, inst);
      rtcReleaseGeometry(inst);
    }
  } else {
    translations.resize(3 * size_t(n));
    for (long i = 0; i < n; ++i) {
      translations[3 * size_t(i)] = float(3 * (i % k));
      translations[3 * size_t(i) + 1] = float(3 * ((i / k) % k));
      translations[3 * size_t(i) + 2] = float(3 * (i / k / k));
    }
    RTCGeometry array = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_USER);
    rtcSetGeometryUserPrimitiveCount(array, unsigned(n));
    rtcSetGeometryBoundsFunction(array, arrayBounds, nullptr);
    rtcCommitGeometry(array);
    rtcAttachGeometry(top, array);
    rtcReleaseGeometry(array);
  }
  const double create = bench::secondsSince(start);
  const auto commitStart = bench::Clock::now();
  rtcCommitScene(top);
  const double commit = bench::secondsSince(commitStart);
  std::printf("create %.9g\ncommit %.9g\nheld_bytes %lld\npeak_bytes %lld\n", create, commit,
              bench::statusBytes("VmRSS") - before, bench::statusBytes("VmHWM") - before);
  rtcReleaseScene(top);
  rtcReleaseScene(mesh);
  rtcReleaseDevice(device);
  return 0;
}
