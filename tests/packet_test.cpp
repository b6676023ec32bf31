// Embree's 16-wide packets against its single-ray path on the same rays. The two are different
// kernels, so a ray through a shared edge may report either triangle: such ties (both hits at
// the same t within a few ULP) are listed, not counted; anything else must agree exactly.
#include <bit>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <random>
#include <span>

#include <glm/geometric.hpp>

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include "camera.h"
#include "embree_intersector.h"
#include "eye_light.h"
#include "gltf_loader.h"
#include "image_output.h"
#include "ray_tree_report.h"
#include "renderer.h"
#include "scene_builder.h"
#include "scene_loader.h"
#include "surface_interaction.h"

using glm::vec3;
using rt::Color;

namespace {

// two hits within 8 ULP of t: the same point on a shared edge or vertex
constexpr float kTieUlps = 8.0f;

bool sameT(float a, float b) {
  return std::abs(a - b) <=
         kTieUlps * std::numeric_limits<float>::epsilon() * std::max(std::abs(a), std::abs(b));
}

rt::EmbreeIntersector intersector(const rt::Scene& scene, bool packets) {
  rt::EmbreeOptions options;
  options.packets = packets;
  return rt::EmbreeIntersector(scene, options);
}

// Glass over a bumpy grid, a glass and a mirror sphere, a plane and two lights: every kind of
// crossing a shadow ray can make, and many shared edges.
rt::Scene mixedScene(int width, int height) {
  rt::test::SceneBuilder b(width, height);
  b.render().ambient = Color(0.05f);
  b.camera().from = vec3(0, 2.2f, 4.5f);
  b.camera().to = vec3(0, -0.3f, 0);
  rt::Material matte;
  matte.diffuse = Color(0.7f, 0.6f, 0.5f);
  rt::Material glass;
  glass.diffuse = Color(0.0f);
  glass.specular = Color(0.5f);
  glass.transmit = Color(0.9f, 0.7f, 0.5f);
  glass.reflect = Color(0.1f);
  rt::Material tinted = glass;
  tinted.transmit = Color(0.4f, 0.8f, 0.6f);
  rt::Material mirror;
  mirror.diffuse = Color(0.1f);
  mirror.reflect = Color(0.8f);
  b.material("matte", matte);
  b.material("glass", glass);
  b.material("tinted", tinted);
  b.material("mirror", mirror);
  b.plane(vec3(0, -1, 0), vec3(0, 1, 0), "matte");
  b.mesh(rt::test::bumpyGrid(48), "matte");
  rt::TriangleMesh pane = rt::test::bumpyGrid(6);  // a coarse translucent sheet above the grid
  for (vec3& p : pane.positions) p.y += 1.6f;
  b.mesh(pane, "tinted");
  b.sphere(vec3(-0.6f, 0.1f, 0.3f), 0.45f, "glass");
  b.sphere(vec3(0.7f, 0.0f, -0.4f), 0.4f, "mirror");
  b.light(rt::PointLight{vec3(1, 4, 2), Color(1.0f), vec3(1, 0, 0)});
  b.light(rt::DirectionalLight{glm::normalize(vec3(-0.5f, -2, -1)), Color(0.5f)});
  return b.build();
}

// Every pixel centre's camera ray, 4×4 pixel blocks in a row, as the renderer batches them.
std::vector<rt::Ray> cameraRays(const rt::Scene& s) {
  const rt::PinholeCamera camera(s.camera, s.image.width, s.image.height);
  std::vector<rt::Ray> rays;
  for (int by = 0; by < s.image.height; by += 4)
    for (int bx = 0; bx < s.image.width; bx += 4)
      for (int y = by; y < std::min(by + 4, s.image.height); ++y)
        for (int x = bx; x < std::min(bx + 4, s.image.width); ++x)
          rays.push_back(camera.ray(x + 0.5, y + 0.5));
  return rays;
}

bool sameSurface(const rt::Hit& a, const rt::Hit& b) {
  return a.kind == b.kind && a.shape == b.shape && a.prim == b.prim && a.instance == b.instance;
}

struct Agreement {
  size_t rays = 0, hits = 0, ties = 0, disagreements = 0;
  double worstRelativeT = 0.0;
};

Agreement compareCameraHits(const rt::Scene& s) {
  const std::vector<rt::Ray> rays = cameraRays(s);
  std::vector<rt::Hit> packet(rays.size()), single(rays.size());
  intersector(s, true).intersectCoherent(rays, packet);
  intersector(s, false).intersectCoherent(rays, single);
  Agreement a;
  a.rays = rays.size();
  for (size_t i = 0; i < rays.size(); ++i) {
    if (packet[i].found()) ++a.hits;
    if (sameSurface(packet[i], single[i])) {
      if (packet[i].found())
        a.worstRelativeT =
            std::max(a.worstRelativeT, std::abs(double(packet[i].t) - single[i].t) / single[i].t);
    } else if (packet[i].found() && single[i].found() && sameT(packet[i].t, single[i].t)) {
      ++a.ties;
    } else {
      ++a.disagreements;
    }
  }
  return a;
}

}  // namespace

TEST(Packets, CameraPacketsFindTheSingleRayHits) {
  const rt::Scene s = mixedScene(160, 120);
  const Agreement a = compareCameraHits(s);
  std::printf(
      "mixed scene: %zu rays, %zu hits, %zu edge ties listed, worst relative t difference %.3g\n",
      a.rays, a.hits, a.ties, a.worstRelativeT);
  EXPECT_GT(a.hits, a.rays / 2);  // the comparison is about hits, not background
  EXPECT_EQ(a.disagreements, 0u);
  EXPECT_LE(a.ties, a.rays / 200);
  EXPECT_LE(a.worstRelativeT, 1e-5);
}

TEST(Packets, CameraPacketsOnAScannedMesh) {
  const std::filesystem::path file =
      std::filesystem::path(RT_SOURCE_DIR) /
      "../shared/scenes-ext/classic/stanford-bunny/stanford-bunny.glb";
  if (!std::filesystem::exists(file)) GTEST_SKIP() << "../shared/scenes-ext is absent: " << file;
  std::vector<std::string> warnings;
  rt::FileAccess access;
  access.allowOutsidePaths = true;
  rt::Scene s = rt::loadGltf(file, warnings, {.files = access});
  s.image.width = 200;
  s.image.height = 150;
  const Agreement a = compareCameraHits(s);
  std::printf("bunny: %zu rays, %zu hits, %zu edge ties listed, worst relative t difference %.3g\n",
              a.rays, a.hits, a.ties, a.worstRelativeT);
  EXPECT_GT(a.hits, a.rays / 20);
  EXPECT_EQ(a.disagreements, 0u);
  EXPECT_LE(a.ties, a.rays / 200);
  EXPECT_LE(a.worstRelativeT, 1e-5);
}

// Shadow rays from every camera hit toward each light, through glass (two tints), the grid and
// the spheres: a packet's lanes carry different crossings, and each lane must get its own product.
TEST(Packets, ShadowPacketsGiveEachRayItsOwnTransmittance) {
  const rt::Scene s = mixedScene(160, 120);
  const rt::EmbreeIntersector packets = intersector(s, true), single = intersector(s, false);
  const std::vector<rt::Ray> rays = cameraRays(s);
  std::vector<rt::Hit> hits(rays.size());
  single.intersectCoherent(rays, hits);
  for (const rt::Light& light : s.lights) {
    std::vector<rt::Ray> shadow;
    for (size_t i = 0; i < rays.size(); ++i) {
      if (!hits[i].found()) continue;
      const rt::SurfaceInteraction si = rt::surfaceInteraction(s, rays[i], hits[i]);
      rt::Ray r;
      r.origin = si.p + 1e-3f * si.ng * (glm::dot(si.ng, rays[i].direction) < 0 ? 1.0f : -1.0f);
      if (const auto* p = std::get_if<rt::PointLight>(&light)) {
        r.direction = p->position - r.origin;
        r.tMax = 1.0f;
      } else {
        r.direction = -std::get<rt::DirectionalLight>(light).direction;
      }
      shadow.push_back(r);
    }
    std::vector<Color> viaPackets(shadow.size());
    packets.transmittanceCoherent(shadow, viaPackets);
    size_t differ = 0, opaque = 0, partial = 0, distinct = 0;
    Color previous(-1.0f);
    for (size_t i = 0; i < shadow.size(); ++i) {
      const Color one = single.transmittance(shadow[i]);
      if (one != viaPackets[i]) ++differ;
      if (one == Color(0.0f))
        ++opaque;
      else if (one != Color(1.0f))
        ++partial;
      if (one != previous) ++distinct;
      previous = one;
    }
    std::printf(
        "%zu shadow rays: %zu opaque, %zu partial, %zu changes along the batch, %zu differ\n",
        shadow.size(), opaque, partial, distinct, differ);
    // The scene must exercise what the test is for: blocked, partial and free lanes, mixed.
    EXPECT_GT(opaque, 0u);
    EXPECT_GT(partial, shadow.size() / 20);
    EXPECT_GT(distinct, shadow.size() / 50);
    EXPECT_LE(differ, shadow.size() / 1000);  // a ray through a shared edge of the pane
  }
}

// Six planes, two of them glass (one absorbing), crossing in every direction: packets test the
// planes on their own lanes (closestPlanes, planesBlockLanes), single rays one plane at a time.
// Each ray must find the same plane at the same t, bit for bit, each lowering the range for the
// next; each shadow ray must cross the same glass, in order, until an opaque plane blocks it.
TEST(Packets, PlanesOnPacketLanesAsOnSingleRays) {
  rt::test::SceneBuilder b;
  rt::Material glass;
  glass.diffuse = Color(0.0f);
  glass.transmit = Color(0.8f, 0.6f, 0.4f);
  b.material("glass", glass);
  glass.attenuationColor = Color(0.7f, 0.5f, 0.9f);
  glass.attenuationDistance = 2.0f;
  b.material("absorbing", glass);
  b.plane(vec3(0, -1, 0), vec3(0, 1, 0));
  b.plane(vec3(0, 4, 0), vec3(0.1f, -1, 0.2f));
  b.plane(vec3(3, 0, 0), vec3(-1, 0.05f, 0), "glass");
  b.plane(vec3(-3, 0, 0), vec3(1, 0.3f, -0.1f));
  b.plane(vec3(0, 0, 2), vec3(0.2f, 0.1f, -1), "absorbing");
  b.plane(vec3(0, 0, -6), vec3(0, 0, 1));
  const rt::Scene s = b.build();
  const rt::EmbreeIntersector packets = intersector(s, true), single = intersector(s, false);
  std::mt19937 rng(20261225);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  const auto bits = [](float v) { return std::bit_cast<uint32_t>(v); };
  size_t hits = 0, far = 0, blocked = 0, partial = 0, free = 0, differ = 0;
  for (int batch = 0; batch < 200; ++batch) {
    const size_t count = 1 + size_t(batch % 37);  // whole packets and a remainder
    std::vector<rt::Ray> rays(count), shadow(count);
    for (size_t i = 0; i < count; ++i) {
      const vec3 origin(2.5f * u(rng), 1.5f * u(rng), 1.5f * u(rng) - 1.0f);
      rays[i] = {origin, glm::normalize(vec3(u(rng), u(rng), u(rng)) + 1e-3f)};
      if (i % 5 == 0) rays[i].tMax = 0.5f + 4.0f * (u(rng) + 1.0f);  // a shorter range
      const vec3 target(6.0f * u(rng), 6.0f * u(rng), 6.0f * u(rng));
      shadow[i] = i % 3 == 0 ? rt::Ray{origin, rays[i].direction}  // unbounded, as to the sun
                             : rt::Ray{origin, target - origin, 1.0f};
    }
    std::vector<rt::Hit> viaPackets(count);
    packets.intersectCoherent(rays, viaPackets);
    std::vector<Color> shadowPackets(count);
    packets.transmittanceCoherent(shadow, shadowPackets);
    for (size_t i = 0; i < count; ++i) {
      rt::Hit one;
      single.intersect(rays[i], one);
      differ += !sameSurface(one, viaPackets[i]) || bits(one.t) != bits(viaPackets[i].t);
      hits += one.found();
      far += !one.found();
      const Color t = single.transmittance(shadow[i]);
      differ += bits(t.x) != bits(shadowPackets[i].x) || bits(t.y) != bits(shadowPackets[i].y) ||
                bits(t.z) != bits(shadowPackets[i].z);
      blocked += t == Color(0.0f);
      free += t == Color(1.0f);
      partial += t != Color(0.0f) && t != Color(1.0f);
    }
  }
  EXPECT_EQ(differ, 0u);
  // Hits and misses (the shorter ranges), and every kind of shadow answer.
  EXPECT_GT(hits, 2000u);
  EXPECT_GT(far, 50u);
  EXPECT_GT(blocked, 500u);
  EXPECT_GT(partial, 200u);
  EXPECT_GT(free, 50u);
}

namespace {
rt::Framebuffer renderWith(const rt::Scene& scene, bool packets, int threads) {
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, size_t(threads));
  return rt::render(scene, intersector(scene, packets)).image;
}

// Pixels whose 8-bit sRGB value differs by more than `steps` in any channel.
size_t pixelsOver(const rt::Framebuffer& a, const rt::Framebuffer& b, int steps) {
  size_t n = 0;
  for (size_t i = 0; i < a.pixels.size(); ++i)
    for (int c = 0; c < 3; ++c)
      if (std::abs(int(rt::encodeSrgb8(a.pixels[i][c])) - int(rt::encodeSrgb8(b.pixels[i][c]))) >
          steps) {
        ++n;
        break;
      }
  return n;
}
}  // namespace

TEST(Packets, PacketRenderMatchesTheSingleRayRender) {
  const rt::Scene s = mixedScene(160, 120);
  const rt::Framebuffer p = renderWith(s, true, 2), one = renderWith(s, false, 2);
  const size_t over = pixelsOver(p, one, 1);
  std::printf("%zu of %zu pixels differ by more than one 8-bit step\n", over, p.pixels.size());
  EXPECT_LE(over, p.pixels.size() / 500);  // 0.2%: edge ties only
}

TEST(Packets, PacketRenderIsIdenticalOnOneAndTwoThreads) {
  const rt::Scene s = mixedScene(160, 120);
  const rt::Framebuffer one = renderWith(s, true, 1), two = renderWith(s, true, 2);
  EXPECT_EQ(0,
            std::memcmp(one.pixels.data(), two.pixels.data(), one.pixels.size() * sizeof(Color)));
  EXPECT_NE(one.at(20, 20), one.at(100, 80));
}

// --eye-light's batch finds the cosines of the hits it shades from Embree's normal several at a
// time (eye_light.cpp): each ray's radiance must have the bits radiance() gives it alone, on the
// mixed scene's meshes (from the hit normal), spheres and plane (from the scene), in batches of
// 1 to 40 rays.
TEST(Packets, EyeLightBatchGivesEachRayItsOwnRadiance) {
  const rt::Scene s = mixedScene(160, 120);
  const rt::EyeLightShader shader(s);
  const std::vector<rt::Ray> all = cameraRays(s);
  std::vector<rt::Hit> hits(all.size());
  intersector(s, true).intersectCoherent(all, hits);
  size_t triangles = 0, others = 0, differ = 0;
  for (size_t first = 0, count = 1; first < all.size(); first += count, count = count % 40 + 1) {
    const size_t n = std::min(count, all.size() - first);
    std::vector<Color> out(n);
    rt::RayCounters counters;
    shader.shadeCameraRays(std::span(all).subspan(first, n), std::span(hits).subspan(first, n), out,
                           counters);
    EXPECT_EQ(counters.camera, n);
    for (size_t k = 0; k < n; ++k) {
      const Color one = shader.radiance(all[first + k], hits[first + k]);
      differ += std::memcmp(&one, &out[k], sizeof(Color)) != 0;
      const rt::Hit& h = hits[first + k];
      (h.kind == rt::ShapeKind::Triangle ? triangles : others) += h.found();
    }
  }
  EXPECT_EQ(differ, 0u);
  EXPECT_GT(triangles, all.size() / 10);
  EXPECT_GT(others, all.size() / 10);
}

TEST(Packets, EyeLightShadesCameraHitsOnly) {
  rt::Scene s = mixedScene(32, 24);
  rt::RenderOptions options;
  options.shading = rt::CameraShading::EyeLight;
  const rt::RenderResult r = rt::render(s, intersector(s, true), options);
  EXPECT_EQ(r.rays.camera, 32u * 24u);
  EXPECT_EQ(r.rays.shadow + r.rays.reflection + r.rays.refraction, 0u);
  // The centre pixel: k_d·|N·D| from the surface it hits.
  const rt::PinholeCamera camera(s.camera, 32, 24);
  const rt::Ray ray = camera.ray(16.5, 12.5);
  rt::Hit hit;
  ASSERT_TRUE(intersector(s, false).intersect(ray, hit));
  const rt::SurfaceInteraction si = rt::surfaceInteraction(s, ray, hit);
  const float cosine = std::abs(glm::dot(si.ng, glm::normalize(ray.direction)));
  const Color want = s.materials[si.material].diffuse * cosine;
  // Embree's hit normal (robust traversal's, the default) against the double rebuild: a few ULP.
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(r.image.at(16, 12)[c], want[c], 4e-6f * want[c] + 1e-7f);
}

// The backend's hits with the triangle normal dropped: --eye-light then rebuilds it from the scene.
class WithoutHitNormals : public rt::Intersector {
 public:
  explicit WithoutHitNormals(const rt::Intersector& inner) : inner_(inner) {}
  bool intersect(const rt::Ray& ray, rt::Hit& hit) const override {
    const bool found = inner_.intersect(ray, hit);
    hit.ng = vec3(0.0f);
    return found;
  }
  void intersectCoherent(std::span<const rt::Ray> rays, std::span<rt::Hit> hits) const override {
    inner_.intersectCoherent(rays, hits);
    for (rt::Hit& h : hits) h.ng = vec3(0.0f);
  }
  Color transmittance(const rt::Ray& ray) const override { return inner_.transmittance(ray); }
  rt::IntersectorStats stats() const override { return inner_.stats(); }

 private:
  const rt::Intersector& inner_;
};

// --eye-light on baked triangles with a constant k_d takes the cosine from Embree's hit normal
// and never reads the mesh; it must give what the full surface rebuild gives.
TEST(Packets, EyeLightFromTheHitNormalMatchesTheSceneNormal) {
  rt::Scene s = mixedScene(64, 48);
  const rt::EmbreeIntersector embree = intersector(s, true);
  rt::RenderOptions options;
  options.shading = rt::CameraShading::EyeLight;
  const rt::Framebuffer fast = rt::render(s, embree, options).image;
  const rt::Framebuffer full = rt::render(s, WithoutHitNormals(embree), options).image;
  // The fast path is taken: the render's camera packets report a normal on the grid's triangles.
  const rt::PinholeCamera camera(s.camera, 64, 48);
  std::vector<rt::Ray> rays;
  for (int y = 0; y < 48; ++y)
    for (int x = 0; x < 64; ++x) rays.push_back(camera.ray(x + 0.5, y + 0.5));
  std::vector<rt::Hit> hits(rays.size());
  embree.intersectCoherent(rays, hits);
  size_t withNormal = 0;
  for (const rt::Hit& hit : hits)
    withNormal += hit.kind == rt::ShapeKind::Triangle && hit.ng != vec3(0.0f);
  EXPECT_GT(withNormal, 64u * 48u / 10u);
  float worst = 0;
  for (size_t i = 0; i < fast.pixels.size(); ++i)
    for (int c = 0; c < 3; ++c) {
      const float a = fast.pixels[i][c], b = full.pixels[i][c];
      worst = std::max(worst, std::abs(a - b) / std::max(b, 1e-6f));
    }
  std::printf(
      "eye-light, hit normal against scene normal: %zu triangle pixels, worst relative difference "
      "%.3g\n",
      withNormal, worst);
  // Embree's float cross product against the double one of the same float vertices: a few ULP
  // (1.04e-5 at most here in robust traversal, the default; below 1e-5 in the fast one).
  EXPECT_LE(worst, 2e-5f);

  // Vertex colours vary k_d per hit: the fast path must step aside for them.
  for (rt::TriangleMesh& m : s.meshes) {
    m.colors.clear();
    for (size_t v = 0; v < m.positions.size(); ++v)
      m.colors.push_back(Color(0.2f + 0.8f * float(v % 7) / 6.0f, 0.5f, 1.0f));
  }
  const rt::EmbreeIntersector coloured = intersector(s, true);
  const rt::Framebuffer fastColoured = rt::render(s, coloured, options).image;
  const rt::Framebuffer fullColoured = rt::render(s, WithoutHitNormals(coloured), options).image;
  float worstColoured = 0;
  for (size_t i = 0; i < fastColoured.pixels.size(); ++i)
    for (int c = 0; c < 3; ++c)
      worstColoured =
          std::max(worstColoured, std::abs(fastColoured.pixels[i][c] - fullColoured.pixels[i][c]));
  EXPECT_LE(worstColoured, 1e-6f);
}

// --pixel explains the pixel the render made: its camera ray goes through the same packet. The
// Cornell box has corner-line pixels where the packet and single-ray kernels pick different walls.
TEST(Packets, PixelRayTreeFollowsThePacketRender) {
  const std::filesystem::path file =
      std::filesystem::path(RT_SOURCE_DIR) / "scenes/models/cornell-box/CornellBox-Original.glb";
  std::vector<std::string> warnings;
  rt::Scene s = rt::loadGltf(file, warnings);
  s.image.width = 640;  // the size where corner-line ties show (55 pixels at 640×640)
  s.image.height = 640;
  const rt::EmbreeIntersector packets = intersector(s, true), single = intersector(s, false);
  const rt::Framebuffer image = rt::render(s, packets).image,
                        singleImage = rt::render(s, single).image;
  size_t differ = 0, packetDiffers = 0;
  for (int y = 0; y < s.image.height; ++y)
    for (int x = 0; x < s.image.width; ++x) {
      // Every pixel where the two kernels disagree, and one in 997 of the rest.
      const bool tie = image.at(x, y) != singleImage.at(x, y);
      if (!tie && (y * s.image.width + x) % 997 != 0) continue;
      packetDiffers += tie;
      Color value;
      rt::tracePixel(s, packets, x, y, value);
      if (value != image.at(x, y)) ++differ;
    }
  std::printf(
      "%zu pixels where packets and single rays differ; --pixel differs from the render on %zu\n",
      packetDiffers, differ);
  EXPECT_GT(packetDiffers, 0u);  // the case this test is about occurs
  EXPECT_EQ(differ, 0u);
}
