// Embree's build qualities: Low (Morton) and High (spatial splits) build other trees over the same
// triangles, and a scene without exact ties renders as Medium renders it.
#include <cmath>
#include <cstdio>
#include <cstring>

#include <glm/geometric.hpp>

#include <gtest/gtest.h>

#include "embree_intersector.h"
#include "renderer.h"
#include "scene_builder.h"

using glm::vec3;
using rt::Color;

namespace {

// A bumpy floor, a translucent sheet over it, a mirror sphere and two lights: camera, shadow,
// reflection and refraction rays all cross the triangles.
rt::Scene meshScene() {
  rt::test::SceneBuilder b(96, 72);
  b.camera().from = vec3(0.3f, 2.2f, 4.5f);
  b.camera().to = vec3(0, -0.3f, 0);
  b.render().ambient = Color(0.05f);
  rt::Material matte, glass, mirror;
  matte.diffuse = Color(0.7f, 0.6f, 0.5f);
  matte.specular = Color(0.3f);
  glass.diffuse = Color(0.0f);
  glass.transmit = Color(0.8f, 0.6f, 0.4f);
  glass.reflect = Color(0.1f);
  mirror.diffuse = Color(0.1f);
  mirror.reflect = Color(0.8f);
  b.material("matte", matte);
  b.material("glass", glass);
  b.material("mirror", mirror);
  b.mesh(rt::test::bumpyGrid(64, -0.5f), "matte");
  b.mesh(rt::test::bumpyGrid(7, 1.1f), "glass");
  b.sphere(vec3(0.6f, 0.1f, -0.3f), 0.4f, "mirror");
  b.light(rt::PointLight{vec3(1, 4, 2), Color(1.0f), vec3(1, 0, 0)});
  b.light(rt::DirectionalLight{glm::normalize(vec3(-0.5f, -2, -1)), Color(0.5f)});
  return b.build();
}

rt::Framebuffer renderWith(const rt::Scene& scene, rt::BuildQuality quality,
                           uint64_t* bytes = nullptr) {
  const rt::EmbreeIntersector embree(scene, rt::EmbreeOptions{.quality = quality, .robust = false});
  if (bytes) *bytes = embree.memoryBytes();
  return rt::render(scene, embree).image;
}

}  // namespace

TEST(EmbreeBuildQuality, LowAndHighRenderTheImageMediumRenders) {
  const rt::Scene scene = meshScene();
  uint64_t mediumBytes = 0, lowBytes = 0, highBytes = 0;
  const rt::Framebuffer medium = renderWith(scene, rt::BuildQuality::Medium, &mediumBytes);
  // Embree's triangle test does not depend on the tree: the same closest hit gives the same t,
  // u and v, so without ties (no coplanar overlaps, no ray exactly through a shared edge here)
  // the images are equal bit for bit.
  for (const rt::BuildQuality quality : {rt::BuildQuality::Low, rt::BuildQuality::High}) {
    SCOPED_TRACE(int(quality));
    const rt::Framebuffer other =
        renderWith(scene, quality, quality == rt::BuildQuality::Low ? &lowBytes : &highBytes);
    ASSERT_EQ(other.pixels.size(), medium.pixels.size());
    size_t differ = 0;
    for (size_t i = 0; i < medium.pixels.size(); ++i)
      differ += std::memcmp(&other.pixels[i], &medium.pixels[i], sizeof(Color)) != 0;
    EXPECT_EQ(differ, 0u);
  }
  // The scene is not flat, and the qualities did build different trees (so equal images say
  // something).
  EXPECT_NE(medium.at(10, 10), medium.at(60, 50));
  std::printf("acceleration bytes: low %llu, medium %llu, high %llu\n",
              (unsigned long long)lowBytes, (unsigned long long)mediumBytes,
              (unsigned long long)highBytes);
  EXPECT_TRUE(lowBytes != mediumBytes || highBytes != mediumBytes);
}
