// Mesh instances in both backends (hits, shading, memory) and the shared cut-out and BLEND
// coverage routines, on scenes built here.
#include <cmath>
#include <cstring>
#include <functional>
#include <map>
#include <memory>
#include <string>

#include <tbb/global_control.h>

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include <gtest/gtest.h>

#include "embree_intersector.h"
#include "naive_intersector.h"
#include "renderer.h"
#include "scene_builder.h"
#include "surface_interaction.h"

using glm::dmat4;
using glm::dvec3;
using glm::vec3;
using rt::Color;
using rt::test::SceneBuilder;

namespace {

struct Backend {
  const char* name;
  std::function<std::unique_ptr<rt::Intersector>(const rt::Scene&)> make;
};

std::vector<Backend> backends() {
  rt::EmbreeOptions robust;
  robust.robust = true;
  rt::NaiveOptions naiveDouble;
  naiveDouble.precision = rt::Precision::Double;
  // However few the placements, as the instance array (embree_instance_array.h), with packets
  // and without.
  rt::EmbreeOptions array;
  array.instanceArrayFrom = 0;
  rt::EmbreeOptions arraySingle = array;
  arraySingle.packets = false;
  return {
      {"embree", [](const rt::Scene& s) { return std::make_unique<rt::EmbreeIntersector>(s); }},
      {"embree robust",
       [robust](const rt::Scene& s) { return std::make_unique<rt::EmbreeIntersector>(s, robust); }},
      {"embree instance array",
       [array](const rt::Scene& s) { return std::make_unique<rt::EmbreeIntersector>(s, array); }},
      {"embree instance array, single rays",
       [arraySingle](const rt::Scene& s) {
         return std::make_unique<rt::EmbreeIntersector>(s, arraySingle);
       }},
      {"naive float", [](const rt::Scene& s) { return std::make_unique<rt::NaiveIntersector>(s); }},
      {"naive double",
       [naiveDouble](const rt::Scene& s) {
         return std::make_unique<rt::NaiveIntersector>(s, naiveDouble);
       }},
  };
}

// For scenes that give object ids by hand: a placement's id carried through must not be 0.
rt::Scene emptyScene(int width, int height) { return SceneBuilder(width, height).build(); }

// The unit square [0, 1]² in the object's z = 0 plane, wound to face +z; texcoords (x, y).
// Triangle 0 is the half below the diagonal (x > y), triangle 1 the half above it.
rt::TriangleMesh unitQuad(uint32_t material = 0) {
  rt::TriangleMesh m;
  m.name = "quad";
  m.positions = {vec3(0, 0, 0), vec3(1, 0, 0), vec3(1, 1, 0), vec3(0, 1, 0)};
  m.triangles = {glm::uvec3(0, 1, 2), glm::uvec3(0, 2, 3)};
  m.texcoords[0] = {glm::vec2(0, 0), glm::vec2(1, 0), glm::vec2(1, 1), glm::vec2(0, 1)};
  m.material = material;
  return m;
}

// An octahedron pulled out of shape, so that mirror images differ; smooth normals.
rt::TriangleMesh lopsidedOctahedron() {
  rt::TriangleMesh m;
  m.name = "octahedron";
  m.positions = {vec3(1.3f, 0.1f, 0),  vec3(-0.8f, 0, 0.1f),   vec3(0.2f, 1.1f, 0),
                 vec3(0, -0.7f, 0.2f), vec3(0.1f, 0.3f, 0.9f), vec3(-0.3f, 0, -1.0f)};
  m.triangles = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4},
                 {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
  for (const vec3& p : m.positions) m.normals.push_back(glm::normalize(p));
  return m;
}

// What a loader baking one placement writes: world-space float vertices, normals by the inverse
// transpose, and the winding swapped when the transform mirrors.
rt::TriangleMesh bake(const rt::TriangleMesh& mesh, const rt::AffineTransform& worldFromObject,
                      uint32_t objectId) {
  rt::TriangleMesh baked = mesh;
  baked.instanced = false;
  baked.objectId = objectId;
  for (size_t i = 0; i < mesh.positions.size(); ++i)
    baked.positions[i] = vec3(worldFromObject.pointToWorld(dvec3(mesh.positions[i])));
  for (size_t i = 0; i < mesh.normals.size(); ++i)
    baked.normals[i] = vec3(glm::normalize(worldFromObject.normalToWorld(dvec3(mesh.normals[i]))));
  if (worldFromObject.determinant() < 0.0)
    for (glm::uvec3& t : baked.triangles) std::swap(t.y, t.z);
  return baked;
}

dmat4 translate(dvec3 t) { return glm::translate(dmat4(1.0), t); }
dmat4 rotate(double degrees, dvec3 axis) {
  return glm::rotate(dmat4(1.0), glm::radians(degrees), glm::normalize(axis));
}
dmat4 scale(dvec3 s) { return glm::scale(dmat4(1.0), s); }

// A ray that reaches `target` at t = 5 exactly (in real arithmetic) coming along `direction`.
rt::Ray rayTo(dvec3 target, dvec3 direction) {
  return rt::Ray{vec3(target - 5.0 * direction), vec3(direction)};
}

}  // namespace

// Four placements of the unit quad; rays aimed at object-space points carried to the world by
// hand must report the placement, the triangle, t = 5 and the barycentrics of the aimed point.
TEST(Instancing, HitsLandWherePredicted) {
  SceneBuilder b(1, 1);
  const uint32_t quad = b.instancedMesh(unitQuad());
  struct Placement {
    dmat4 worldFromObject;
    dvec3 direction;  // of the rays aimed at it: from its front, obliquely
  };
  const Placement placements[] = {
      {translate({3, 0, 0}), {0.2, -0.1, -1}},
      {translate({0, 3, 0}) * rotate(30, {0, 0, 1}), {-0.1, 0.15, -1}},
      {translate({-4, 0, 0}) * scale({2, 2, 2}), {0.05, 0.1, -1}},
      // A mirror, then a quarter turn about y: the quad stands in x = 0 and faces +x.
      {translate({0, -3, 0}) * rotate(90, {0, 1, 0}) * scale({-1, 1, 1}), {-1, 0.1, 0.2}},
  };
  for (const Placement& p : placements) b.instance(quad, rt::AffineTransform(p.worldFromObject));
  const rt::Scene s = b.build();

  // Object-space aim points: in triangle 0, (x, y) = (0.7, 0.2) is b1 = 0.5, b2 = 0.2; in
  // triangle 1, (0.2, 0.7) is b1 = 0.2, b2 = 0.5 (p = b0·v0 + b1·v1 + b2·v2).
  struct Aim {
    dvec3 object;
    uint32_t prim;
    float u, v;
  };
  const Aim aims[] = {{{0.7, 0.2, 0}, 0, 0.5f, 0.2f}, {{0.2, 0.7, 0}, 1, 0.2f, 0.5f}};

  for (const Backend& backend : backends()) {
    SCOPED_TRACE(backend.name);
    const auto intersector = backend.make(s);
    for (size_t i = 0; i < std::size(placements); ++i) {
      SCOPED_TRACE("instance " + std::to_string(i));
      const rt::AffineTransform worldFromObject = s.instanceTransform(i);
      for (const Aim& aim : aims) {
        rt::Hit hit;
        ASSERT_TRUE(intersector->intersect(
            rayTo(worldFromObject.pointToWorld(aim.object), placements[i].direction), hit));
        EXPECT_EQ(hit.kind, rt::ShapeKind::Triangle);
        EXPECT_EQ(hit.instance, i);
        EXPECT_EQ(hit.shape, 0u);
        EXPECT_EQ(hit.prim, aim.prim);
        // The ray's origin (|coordinates| < 8) rounds to float by ≤ 4.8e-7 per axis, which moves t
        // by ≤ 1e-6 for these rays (|d·n| ≥ 0.97|d|); the tests round t a few times more (ULP of 5
        // is 4.8e-7): 5e-6, ten ULPs, and far below any wrong transform's misplacement (≥ 0.1
        // here).
        EXPECT_NEAR(hit.t, 5.0f, 5e-6f);
        EXPECT_NEAR(hit.u, aim.u, 1e-5f);
        EXPECT_NEAR(hit.v, aim.v, 1e-5f);
      }
      // Just outside the quad's x = 1 edge (in object space): nothing there.
      rt::Hit miss;
      EXPECT_FALSE(intersector->intersect(
          rayTo(worldFromObject.pointToWorld({1.05, 0.5, 0}), placements[i].direction), miss));
    }
  }
}

namespace {

// A lit floor and four placements of the lopsided octahedron; the floor reflects, so secondary
// rays meet the placements too. Only rigid motions, uniform scales and mirrors: under those,
// interpolating object normals and then transforming equals interpolating baked unit normals.
rt::Scene octahedraScene(bool instanced) {
  SceneBuilder b(64, 48);
  b.render().ambient = Color(0.1f);
  b.camera().from = vec3(0, 1.5f, 7);
  b.camera().to = vec3(0, 0.2f, 0);
  b.camera().fovY = 50;
  b.light(rt::PointLight{vec3(2, 5, 4), Color(8.0f)});
  rt::Material floor;
  floor.diffuse = Color(0.6f);
  floor.reflect = Color(0.25f);
  b.material("floor", floor);
  rt::Material shiny;
  shiny.diffuse = Color(0.2f, 0.5f, 0.8f);
  shiny.specular = Color(0.5f);
  shiny.shininess = 40;
  b.material("shiny", shiny);
  b.plane(vec3(0, -1.2f, 0), vec3(0, 1, 0), "floor");  // object 0; the octahedra are 1 to 4

  const dmat4 placements[] = {
      translate({-2.4, 0, 0}), rotate(37, {1, 1, 0.3}),
      translate({2.3, 0.2, 0.4}) * scale({0.7, 0.7, 0.7}),
      translate({0.3, 1.6, -1.5}) * rotate(20, {0, 0, 1}) * scale({1, -1, 1}),  // mirrored
  };
  const rt::TriangleMesh mesh = lopsidedOctahedron();
  const uint32_t prototype = instanced ? b.instancedMesh(mesh, "shiny") : 0;
  for (const dmat4& placement : placements) {
    const rt::AffineTransform worldFromObject(placement);
    if (instanced)
      b.instance(prototype, worldFromObject);
    else
      b.mesh(bake(mesh, worldFromObject, 0), "shiny");  // the builder gives the id
  }
  return b.build();
}

}  // namespace

TEST(Instancing, InstancedAndBakedRenderAlike) {
  const rt::Scene instanced = octahedraScene(true), baked = octahedraScene(false);
  rt::RenderOptions options;
  options.aovs.id = true;
  for (const Backend& backend : backends()) {
    SCOPED_TRACE(backend.name);
    const rt::RenderResult a = rt::render(instanced, *backend.make(instanced), options);
    const rt::RenderResult b = rt::render(baked, *backend.make(baked), options);
    // Both place the same surface; they differ only by where the double-to-float roundings fall
    // (object-space barycentrics carried out by the transform, or world-space ones on rounded
    // vertices): a few float ULPs in the shading inputs, which the n = 40 highlight amplifies
    // about 40-fold. Measured worst, relative to max(1, value): 2.7e-6 (naive double) to
    // 6.6e-6 (Embree); 2e-5 leaves a margin and still shows a wrong normal, point or id
    // in a single pixel.
    std::map<uint32_t, int> pixelsOf;
    double worst = 0;
    for (int y = 0; y < a.image.height; ++y)
      for (int x = 0; x < a.image.width; ++x) {
        for (int c = 0; c < 3; ++c) {
          const double want = b.image.at(x, y)[c];
          worst =
              std::max(worst, std::abs(a.image.at(x, y)[c] - want) / std::max(1.0, std::abs(want)));
        }
        EXPECT_EQ(a.aovs.at(x, y).id, b.aovs.at(x, y).id) << "pixel " << x << ", " << y;
        ++pixelsOf[a.aovs.at(x, y).id];
      }
    EXPECT_LE(worst, 2e-5);
    for (uint32_t id = 0; id <= 4; ++id)
      EXPECT_GT(pixelsOf[id], 20) << "object " << id << " is in view";
  }
}

// The mirrored placement's normal: the object's by the inverse transpose, which is the baked
// mesh's winding normal once baking swapped the winding (and the reverse of the unswapped one).
TEST(Instancing, MirroredInstanceNormalMatchesTheBakedMesh) {
  dmat4 shear(1.0);
  shear[1][0] = 0.6;   // x += 0.6·y
  shear[2][1] = -0.4;  // y −= 0.4·z
  const dmat4 placements[] = {
      translate({0, -3, 0}) * rotate(90, {0, 1, 0}) * scale({-1, 1, 1}),
      // Mirrored, sheared and scaled unevenly: here the inverse transpose differs from the
      // matrix itself, and the tilted triangle's normal from an axis.
      translate({1, 2, -1}) * shear * scale({-2, 1, 0.5}) * rotate(25, {1, 0, 0}),
  };
  for (size_t k = 0; k < std::size(placements); ++k) {
    SCOPED_TRACE("placement " + std::to_string(k));
    rt::Scene instanced = emptyScene(1, 1), baked = emptyScene(1, 1);
    const rt::AffineTransform worldFromObject(placements[k]);
    ASSERT_LT(worldFromObject.determinant(), 0.0);
    rt::TriangleMesh quad = unitQuad(0);
    quad.instanced = true;
    instanced.meshes.push_back(quad);
    instanced.addInstance(0, worldFromObject, 7);
    baked.meshes.push_back(bake(unitQuad(0), worldFromObject, 7));
    const dvec3 toFront = glm::normalize(worldFromObject.normalToWorld({0, 0, 1}));
    const rt::Ray ray =
        rayTo(worldFromObject.pointToWorld({0.7, 0.2, 0}), -toFront + dvec3(0.05, 0.1, 0.02));

    for (const Backend& backend : backends()) {
      SCOPED_TRACE(backend.name);
      rt::Hit a, b;
      ASSERT_TRUE(backend.make(instanced)->intersect(ray, a));
      ASSERT_TRUE(backend.make(baked)->intersect(ray, b));
      const rt::SurfaceInteraction sa = rt::surfaceInteraction(instanced, ray, a);
      const rt::SurfaceInteraction sb = rt::surfaceInteraction(baked, ray, b);
      if (k == 0) {
        // Object +z, mirrored in x (no change) and turned a quarter about y: world +x. The world
        // winding of the unswapped vertices would give −x.
        EXPECT_NEAR(sa.ng.x, 1.0f, 1e-6f);
        EXPECT_NEAR(sa.ng.y, 0.0f, 1e-6f);
        EXPECT_NEAR(sa.ng.z, 0.0f, 1e-6f);
      }
      // Unit normals from float vertices a few units from the origin: a few float ULPs apart.
      for (int c = 0; c < 3; ++c) {
        EXPECT_NEAR(sa.ng[c], sb.ng[c], 1e-6f);
        EXPECT_NEAR(sa.ns[c], sb.ns[c], 1e-6f);
        EXPECT_NEAR(sa.p[c], sb.p[c], 2e-6f);
      }
      // The error box the offset relies on reaches the baked surface (the rounded placement).
      const rt::TriangleMesh& m = baked.meshes[0];
      const glm::uvec3 tri = m.triangles[b.prim];
      const dvec3 v0(m.positions[tri.x]), v1(m.positions[tri.y]), v2(m.positions[tri.z]);
      const dvec3 n = glm::normalize(glm::cross(v1 - v0, v2 - v0));
      EXPECT_LE(std::abs(glm::dot(n, dvec3(sa.p) - v0)), glm::dot(glm::abs(n), dvec3(sa.pError)));
      EXPECT_EQ(sa.objectId, 7u);
      EXPECT_EQ(sa.mesh, &instanced.meshes[0]);
      // The texture coordinates are the object's, whatever the placement: the aimed point's (x, y).
      EXPECT_NEAR(sa.uv[0].x, 0.7f, 1e-5f);
      EXPECT_NEAR(sa.uv[0].y, 0.2f, 1e-5f);
    }
  }
}

// A big triangle hit near the origin: the rounding of its far vertices (what the naive backend
// and a baked copy trace) dwarfs the rounding of the small hit point, and the instanced hit's
// error bound must still reach that rounded surface, or spawned rays could start behind it.
TEST(Instancing, ErrorBoundCoversTheRoundedPlacement) {
  // Off centre, so that the vertices' roundings do not cancel at the origin by symmetry.
  const rt::AffineTransform worldFromObject(rotate(33, {1, 2, 3}) * translate({-1300, -700, 0}) *
                                            scale({2000, 1900, 1}));
  const dvec3 origin = worldFromObject.pointToObject({0, 0, 0});
  SceneBuilder instancedBuilder(1, 1), bakedBuilder(1, 1);
  instancedBuilder.instance(instancedBuilder.instancedMesh(unitQuad()), worldFromObject);
  bakedBuilder.mesh(bake(unitQuad(), worldFromObject, 0));
  const rt::Scene instanced = instancedBuilder.build(), baked = bakedBuilder.build();
  const dvec3 toFront = glm::normalize(worldFromObject.normalToWorld({0, 0, 1}));
  for (const Backend& backend : backends()) {
    SCOPED_TRACE(backend.name);
    const auto intersector = backend.make(instanced);
    int checked = 0;
    for (int i = 0; i < 64; ++i) {
      // Object points within about 0.04 of the world origin.
      const dvec3 aim = origin + dvec3(5e-6 * (i % 8 - 3.5), 5e-6 * (i / 8 - 3.5), 0);
      const rt::Ray ray =
          rayTo(worldFromObject.pointToWorld(aim), -toFront + dvec3(0.01, 0.02, -0.03));
      rt::Hit hit;
      if (!intersector->intersect(ray, hit)) continue;
      const rt::SurfaceInteraction si = rt::surfaceInteraction(instanced, ray, hit);
      const rt::TriangleMesh& m = baked.meshes[0];
      const glm::uvec3 tri = m.triangles[hit.prim];  // baking kept the winding: det > 0
      const dvec3 v0(m.positions[tri.x]), v1(m.positions[tri.y]), v2(m.positions[tri.z]);
      const dvec3 n = glm::normalize(glm::cross(v1 - v0, v2 - v0));
      EXPECT_LE(std::abs(glm::dot(n, dvec3(si.p) - v0)), glm::dot(glm::abs(n), dvec3(si.pError)))
          << "aim " << i;
      ++checked;
    }
    EXPECT_EQ(checked, 64);
  }
}

namespace {

// A 100 × 100 grid of quads over [0, 1]², gently bumped: 20,000 triangles.
rt::TriangleMesh grid() {
  constexpr int n = 100;
  rt::TriangleMesh m;
  m.name = "grid";
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      const float x = float(i) / n, y = float(j) / n;
      m.positions.push_back(vec3(x, y, 0.05f * std::sin(12.0f * x) * std::cos(9.0f * y)));
    }
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const unsigned a = unsigned(j * (n + 1) + i), b = a + 1, c = a + unsigned(n + 1), d = c + 1;
      m.triangles.push_back({a, b, d});
      m.triangles.push_back({a, d, c});
    }
  return m;
}

rt::AffineTransform gridPlacement(int i) {
  const int x = i % 5, y = (i / 5) % 5, z = i / 25;
  return rt::AffineTransform(translate({1.5 * x, 1.5 * y, 1.5 * z}) *
                             rotate(7.0 * i, {0.3, 1, 0.2}));
}

}  // namespace

// Measured here (Embree 3.13.5, 2 threads, medium quality): 1 instance 1,273,088 bytes (64 a
// triangle), 125 instances 1,289,216 (×1.013), 125 baked copies 167.8 to 169.9 MB from run to run
// (×132 to ×133, 67 a triangle).
TEST(Instancing, InstancesShareOneBuiltMesh) {
  const rt::TriangleMesh mesh = grid();
  ASSERT_EQ(mesh.triangles.size(), 20000u);
  auto instancedScene = [&](int copies) {
    SceneBuilder b(1, 1);
    const uint32_t prototype = b.instancedMesh(mesh);
    for (int i = 0; i < copies; ++i) b.instance(prototype, gridPlacement(i));
    return b.build();
  };
  const rt::Scene one = instancedScene(1), many = instancedScene(125);
  SceneBuilder bakedBuilder(1, 1);
  for (int i = 0; i < 125; ++i) bakedBuilder.mesh(bake(mesh, gridPlacement(i), 0));
  const rt::Scene baked = bakedBuilder.build();
  ASSERT_EQ(many.triangleCount(), baked.triangleCount());

  const rt::EmbreeIntersector a(one), b(many), c(baked);
  const std::string figures = "bytes: 1 instance " + std::to_string(a.memoryBytes()) +
                              ", 125 instances " + std::to_string(b.memoryBytes()) +
                              ", 125 baked " + std::to_string(c.memoryBytes());
  EXPECT_GT(a.memoryBytes(), 20000u * 20u) << figures;  // the monitor sees the BVH at all
  EXPECT_LT(double(b.memoryBytes()), 1.5 * double(a.memoryBytes())) << figures;
  EXPECT_GT(double(c.memoryBytes()), 50.0 * double(a.memoryBytes())) << figures;
  EXPECT_EQ(a.storedTriangles(), 20000u);
  EXPECT_EQ(b.storedTriangles(), 20000u);
  EXPECT_EQ(c.storedTriangles(), 125u * 20000u);
  // the naive backend tests every placed one
  EXPECT_EQ(rt::NaiveIntersector(many).primitiveCount(), 125u * 20000u);

  // And the 125 placements are all there: a ray down the middle of each hits that one.
  for (int i = 0; i < 125; i += 31) {
    const dvec3 target = many.instanceTransform(size_t(i)).pointToWorld({0.503, 0.497, 0});
    const dvec3 normal = glm::normalize(many.instanceTransform(size_t(i)).normalToWorld({0, 0, 1}));
    rt::Hit hit;
    ASSERT_TRUE(b.intersect(rt::Ray{vec3(target + 0.2 * normal), vec3(-normal)}, hit));
    EXPECT_EQ(hit.instance, uint32_t(i));
  }
}

namespace {

// A cut-out quad at z = 0 before an opaque backdrop at z = −2 (a mesh too, so Embree's traversal
// must go on past a rejected candidate to find it); both glow, so a one-pixel render shows which
// one the camera sees. Instanced: the quad placed at x + 10, doubled in size.
struct CutoutScene {
  rt::Scene scene;
  rt::AffineTransform placement;
  uint32_t quadMaterial = 0;

  CutoutScene(const rt::Material& quadLook, bool instanced) {
    SceneBuilder b(1, 1);
    rt::Material backdrop;
    backdrop.diffuse = Color(0.0f);
    backdrop.emission = Color(0, 1, 0);
    rt::Material look = quadLook;
    look.diffuse = Color(0.0f);
    look.emission = Color(1, 0, 0);
    quadMaterial = b.material("quad", look);
    b.material("backdrop", backdrop);
    rt::TriangleMesh back;
    back.name = "backdrop";
    back.positions = {vec3(-20, -20, -2), vec3(20, -20, -2), vec3(20, 20, -2), vec3(-20, 20, -2)};
    back.triangles = {glm::uvec3(0, 1, 2), glm::uvec3(0, 2, 3)};
    b.mesh(back, "backdrop");  // mesh 0; the quad is mesh 1
    if (instanced) {
      placement = rt::AffineTransform(translate({10, 0, 0}) * scale({2, 2, 2}));
      b.instance(b.instancedMesh(unitQuad(), "quad"), placement);
    } else {
      b.mesh(unitQuad(), "quad");
    }
    scene = b.build();
  }

  // The world point of the quad's (x, y), and rays there: a camera-like ray from z = 3 and a
  // shadow ray from z = 3 to z = −1 (short of the backdrop).
  vec3 at(float x, float y) const { return vec3(placement.pointToWorld({x, y, 0})); }
  rt::Ray view(float x, float y) const { return rt::Ray{at(x, y) + vec3(0, 0, 3), vec3(0, 0, -1)}; }
  rt::Ray shadow(float x, float y) const {
    return rt::Ray{at(x, y) + vec3(0, 0, 3), vec3(0, 0, -4), 1.0f};
  }

  Color pixel(const rt::Intersector& intersector, float x, float y) {
    scene.camera.from = at(x, y) + vec3(0, 0, 3);
    scene.camera.to = at(x, y);
    scene.camera.fovY = 1;
    return rt::render(scene, intersector).image.at(0, 0);
  }
};

rt::Material mask(float alpha) {
  rt::Material m;
  m.alphaMode = rt::AlphaMode::Mask;
  m.alphaCutoff = 0.5f;
  m.alpha = alpha;
  return m;
}

// Texel alphas 0 and 1 side by side, clamped at the edges: bilinear α(x) = clamp(2x − 0.5, 0, 1),
// below the cutoff 0.5 for x < 0.5.
void useHalfTransparentTexture(rt::Scene& s, rt::Material& m) {
  rt::TextureImage image;
  image.width = 2;
  image.height = 1;
  image.texels = {glm::vec4(1, 1, 1, 0), glm::vec4(1, 1, 1, 1)};
  s.images.push_back(image);
  m.diffuseTexture.image = int32_t(s.images.size() - 1);
  m.diffuseTexture.wrapS = rt::Wrap::ClampToEdge;
  m.diffuseTexture.wrapT = rt::Wrap::ClampToEdge;
}

void expectColor(const Color& got, const Color& want, float tolerance) {
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(got[c], want[c], tolerance) << "channel " << c;
}

}  // namespace

TEST(Instancing, CutoutBelowTheThresholdIsInvisibleToEveryRay) {
  for (const bool instanced : {false, true}) {
    for (const float alpha : {0.3f, 0.7f}) {
      SCOPED_TRACE(std::string(instanced ? "instanced" : "baked") + ", alpha " +
                   std::to_string(alpha));
      CutoutScene cut(mask(alpha), instanced);
      const bool visible = alpha >= 0.5f;
      for (const Backend& backend : backends()) {
        SCOPED_TRACE(backend.name);
        const auto intersector = backend.make(cut.scene);
        rt::Hit hit;
        ASSERT_TRUE(intersector->intersect(cut.view(0.6f, 0.3f), hit));
        EXPECT_EQ(hit.shape, visible ? 1u : 0u);  // the quad, or the backdrop behind it
        EXPECT_NEAR(hit.t, visible ? 3.0f : 5.0f, 1e-5f);
        EXPECT_EQ(hit.instance, visible && instanced ? 0u : rt::kNoInstance);
        expectColor(intersector->transmittance(cut.shadow(0.6f, 0.3f)),
                    Color(visible ? 0.0f : 1.0f), 0.0f);
        expectColor(cut.pixel(*intersector, 0.4f, 0.7f), visible ? Color(1, 0, 0) : Color(0, 1, 0),
                    1e-6f);
      }
    }
  }
}

TEST(Instancing, TexturedCutoutBlocksOnlyItsOpaqueHalf) {
  for (const bool instanced : {false, true}) {
    SCOPED_TRACE(instanced ? "instanced" : "baked");
    CutoutScene cut(mask(1.0f), instanced);
    useHalfTransparentTexture(cut.scene, cut.scene.materials[cut.quadMaterial]);
    for (const Backend& backend : backends()) {
      SCOPED_TRACE(backend.name);
      const auto intersector = backend.make(cut.scene);
      // y = 0.62 keeps every aim off the diagonal; α = 0, 0.1, 0.4 | 0.6, 0.9, 1.
      for (const float x : {0.1f, 0.3f, 0.45f, 0.55f, 0.7f, 0.9f}) {
        SCOPED_TRACE("x " + std::to_string(x));
        const bool opaque = x > 0.5f;
        rt::Hit hit;
        ASSERT_TRUE(intersector->intersect(cut.view(x, 0.62f), hit));
        EXPECT_EQ(hit.shape, opaque ? 1u : 0u);
        expectColor(intersector->transmittance(cut.shadow(x, 0.62f)), Color(opaque ? 0.0f : 1.0f),
                    0.0f);
        expectColor(cut.pixel(*intersector, x, 0.62f), opaque ? Color(1, 0, 0) : Color(0, 1, 0),
                    1e-6f);
      }
    }
  }
}

// A cut-out that also transmits: the cut-away half is not there, the rest passes its k_t.
TEST(Instancing, TranslucentCutoutTransmitsOnlyWhereItIsThere) {
  for (const bool instanced : {false, true}) {
    SCOPED_TRACE(instanced ? "instanced" : "baked");
    rt::Material look = mask(1.0f);
    look.transmit = Color(0.5f, 0.25f, 0.125f);
    CutoutScene cut(look, instanced);
    useHalfTransparentTexture(cut.scene, cut.scene.materials[cut.quadMaterial]);
    for (const Backend& backend : backends()) {
      SCOPED_TRACE(backend.name);
      const auto intersector = backend.make(cut.scene);
      expectColor(intersector->transmittance(cut.shadow(0.3f, 0.62f)), Color(1.0f), 0.0f);
      expectColor(intersector->transmittance(cut.shadow(0.8f, 0.62f)), look.transmit, 0.0f);
    }
  }
}

// BLEND: a shadow ray through coverage α and k_t t keeps 1 − α(1 − t) per channel, counted once
// even through the quad's diagonal (both triangles may report the crossing).
TEST(Instancing, BlendShadowTransmittance) {
  rt::Material blend;
  blend.alphaMode = rt::AlphaMode::Blend;
  blend.alpha = 0.4f;
  blend.transmit = Color(0.25f, 0.5f, 1.0f);
  // (0.7, 0.8, 1)
  const Color expected = Color(1.0f) - blend.alpha * (Color(1.0f) - blend.transmit);
  for (const bool instanced : {false, true}) {
    SCOPED_TRACE(instanced ? "instanced" : "baked");
    CutoutScene scene(blend, instanced);
    for (const Backend& backend : backends()) {
      SCOPED_TRACE(backend.name);
      const auto intersector = backend.make(scene.scene);
      // One float rounding in each of 1 − t, α·(…) and 1 − (…): within 2e-7 of the value.
      expectColor(intersector->transmittance(scene.shadow(0.7f, 0.2f)), expected, 2e-7f);
      expectColor(intersector->transmittance(scene.shadow(0.5f, 0.5f)), expected, 2e-7f);
    }
  }
  // Two placements of one mesh in the same place are two surfaces: each placement's own id keeps
  // the crossings apart (the mesh's shared id would merge them into one).
  CutoutScene twice(blend, true);
  twice.scene.addInstance(1, twice.placement, 2);  // the second placement: object 2
  for (const Backend& backend : backends()) {
    SCOPED_TRACE(backend.name);
    expectColor(backend.make(twice.scene)->transmittance(twice.shadow(0.7f, 0.2f)),
                expected * expected, 4e-7f);
  }
}

// Two panes under one object id (a JSON object placing a glTF with two placements of one mesh,
// or two baked primitives): two surfaces, each crossed once: k_t², not k_t.
TEST(Instancing, PlacementsUnderOneObjectIdAreSeparateCrossings) {
  for (const bool instanced : {false, true}) {
    SCOPED_TRACE(instanced ? "instanced" : "baked");
    SceneBuilder b(4, 4);
    rt::Material glass;
    glass.transmit = Color(0.5f);
    const rt::TriangleMesh quad = unitQuad(b.material("glass", glass));
    const rt::AffineTransform near(translate(dvec3(0, 0, 1))), far(translate(dvec3(0, 0, 2)));
    rt::Scene scene;
    if (instanced) {
      const uint32_t prototype = b.instancedMesh(quad, "glass");
      b.instance(prototype, far, b.instance(prototype, near));  // the second under the first's id
      scene = b.build();
    } else {
      // Two baked primitives of one object (a glTF mesh's two primitives): beyond the builder.
      scene = b.build();
      scene.meshes.push_back(bake(quad, near, 7));
      scene.meshes.push_back(bake(quad, far, 7));
    }
    for (const Backend& backend : backends()) {
      SCOPED_TRACE(backend.name);
      const auto intersector = backend.make(scene);
      const rt::Ray shadow{vec3(0.3f, 0.6f, 0.0f), vec3(0, 0, 1), 3.0f};
      expectColor(intersector->transmittance(shadow), Color(0.25f), 1e-7f);
    }
  }
}

// A GPU instance's T·R·S, composed on demand: trsInverse undoes trsMatrix (a rotation by a
// non-unit quaternion, normalised, and a mirroring scale), and instanceWorld composes the
// placement first. Closed forms: the product is the identity to a few double ULPs, and the
// world carries the object's origin to placement · translation.
TEST(Instancing, GpuInstanceTransformsComposeAndInvert) {
  rt::InstanceTRS trs;
  trs.translation = vec3(1.5f, -2.0f, 0.25f);
  trs.rotation = glm::vec4(0.3f, -0.5f, 0.2f, 2.0f);  // |q| ≠ 1
  trs.scale = vec3(2.0f, -0.5f, 3.0f);
  const dmat4 product = rt::trsInverse(trs) * rt::trsMatrix(trs);
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) EXPECT_NEAR(product[c][r], c == r ? 1.0 : 0.0, 1e-14);
  rt::Scene s;
  s.placements.push_back(rt::AffineTransform(translate({10, 0, 0})));
  s.instances.push_back({0, 1, 0, true, trs});
  const dvec3 origin = s.instanceTransform(0).pointToWorld(dvec3(0.0));
  EXPECT_EQ(origin, dvec3(11.5, -2.0, 0.25));
  // A unit x through R·S: length 2 (the scale), in the plane the rotation takes x to.
  const dvec3 x = s.instanceTransform(0).vectorToWorld({1, 0, 0});
  EXPECT_NEAR(glm::length(x), 2.0, 1e-14);
}

// Many placements, some beyond what the instance array can move a ray into: a placement scaled
// by 1e-30 puts every ray's object-space origin past Embree's range, so the array skips it
// (Embree would abort on such a ray) and the placements around it are still hit.
TEST(Instancing, ArraySkipsAPlacementThatMovesRaysOutOfRange) {
  SceneBuilder b(1, 1);
  const uint32_t quad = b.instancedMesh(unitQuad());
  b.instance(quad, rt::AffineTransform(translate({0, 0, 0})));
  b.instance(quad, rt::AffineTransform(translate({0.5, 0.5, 1}) * scale({1e-30, 1e-30, 1e-30})));
  b.instance(quad, rt::AffineTransform(translate({3, 0, 0})));
  const rt::Scene s = b.build();
  rt::EmbreeOptions array;
  array.instanceArrayFrom = 0;
  const rt::EmbreeIntersector intersector(s, array);
  for (const double x : {0.5, 3.5}) {
    rt::Hit hit;
    ASSERT_TRUE(intersector.intersect(rt::Ray{vec3(x, 0.5, 5), vec3(0, 0, -1)}, hit));
    EXPECT_EQ(hit.instance, x < 1 ? 0u : 2u);
    EXPECT_NEAR(hit.t, 5.0f, 1e-6f);
  }
  EXPECT_EQ(intersector.transmittance(rt::Ray{vec3(0.5f, 0.5f, 5), vec3(0, 0, -1), 10}),
            Color(0.0f));
}

// 1,000 GPU-style placements of a lopsided octahedron, each its own T·R·S after one shared
// placement, under a point light; whatever else `b` holds stays.
rt::Scene gpuStylePlacements(SceneBuilder b) {
  b.camera().from = vec3(5, 12, 24);
  b.camera().to = vec3(5, 0, 5);
  b.light(rt::PointLight{vec3(5, 20, 10), Color(400.0f)});
  const uint32_t mesh = b.instancedMesh(lopsidedOctahedron());
  rt::Scene s = b.build();
  s.placements.push_back(rt::AffineTransform(rotate(10, {0, 1, 0})));
  for (int i = 0; i < 1000; ++i) {
    rt::InstanceTRS trs;
    trs.translation = vec3(float(i % 10), float(i / 100) - 5.0f, float((i / 10) % 10));
    trs.rotation = glm::vec4(0.1f * float(i % 7), 0.2f, -0.1f * float(i % 3), 1.0f);
    trs.scale = vec3(0.3f + 0.01f * float(i % 5));
    s.instances.push_back({mesh, uint32_t(i + 1), uint32_t(s.placements.size() - 1), true, trs});
  }
  s.meshes[mesh].objectId = 1;
  return s;
}

// The same scene of 1,000 GPU-style placements (each its own T·R·S after one shared placement)
// rendered with Embree's own instances, with the array, and by the naive backend in double on
// the baked placements. Each traces the surfaces under a float transform (Embree's float world
// matrix, or our float inverse applied in double) where the reference has float world vertices:
// the camera hits' barycentrics differ from the reference's by up to 1.3e-4 (either way,
// measured over 4,000 rays), and the smooth normals with them. Measured worst relative error of
// the images: 2.2e-4 (Embree's instances) and 5.5e-4 (the array), at the octahedra's
// silhouettes; 2e-3 still shows one wrong hit or face (faces differ by ≥ 0.05), and every id
// must match.
TEST(Instancing, ArrayAndEmbreeInstancesRenderAlike) {
  const rt::Scene s = gpuStylePlacements(SceneBuilder(48, 36));
  rt::EmbreeOptions array;
  array.instanceArrayFrom = 0;
  rt::NaiveOptions naiveDouble;
  naiveDouble.precision = rt::Precision::Double;
  rt::RenderOptions options;
  options.aovs.id = true;
  const rt::RenderResult reference = rt::render(s, rt::NaiveIntersector(s, naiveDouble), options);
  int lit = 0;
  std::map<std::string, double> worst;
  for (const auto& [name, intersector] :
       {std::pair<std::string, std::shared_ptr<rt::Intersector>>{
            "embree instances", std::make_shared<rt::EmbreeIntersector>(s)},
        {"instance array", std::make_shared<rt::EmbreeIntersector>(s, array)}}) {
    SCOPED_TRACE(name);
    const rt::RenderResult r = rt::render(s, *intersector, options);
    for (int y = 0; y < r.image.height; ++y)
      for (int x = 0; x < r.image.width; ++x) {
        EXPECT_EQ(r.aovs.at(x, y).id, reference.aovs.at(x, y).id) << x << "," << y;
        lit += reference.image.at(x, y)[0] > 0.0f;
        for (int c = 0; c < 3; ++c) {
          const double want = reference.image.at(x, y)[c];
          worst[name] = std::max(
              worst[name], std::abs(r.image.at(x, y)[c] - want) / std::max(1.0, std::abs(want)));
        }
      }
  }
  EXPECT_GT(lit, 2 * 150);  // the placements fill much of the view, in both images
  EXPECT_LT(worst["embree instances"], 2e-3);
  EXPECT_LT(worst["instance array"], 2e-3);
}

// At medium quality the array's BVH comes from Embree's Morton builder, under a top scene that
// builds a BVH per geometry (here also a baked mirror floor and a glass sphere). It must render
// the bits of the array under the single SAH tree (high quality, which robust mode builds as
// medium), and the same bits on 1 and 3 threads: Embree's parallel Morton sort is stable.
TEST(Instancing, MortonBuiltArrayRendersTheSahBuiltArraysBits) {
  SceneBuilder b(64, 48);
  rt::Material mirror, glass;
  mirror.diffuse = Color(0.2f);
  mirror.reflect = Color(0.7f);
  glass.diffuse = Color(0.0f);
  glass.transmit = Color(0.9f);
  glass.ior = 1.5f;
  b.material("mirror", mirror);
  b.material("glass", glass);
  b.mesh(rt::test::bumpyGrid(16, -6.0f), "mirror");
  b.sphere(vec3(5, 4, 5), 1.5f, "glass");
  const rt::Scene s = gpuStylePlacements(std::move(b));
  rt::EmbreeOptions morton, sah;
  morton.instanceArrayFrom = sah.instanceArrayFrom = 0;
  sah.quality = rt::BuildQuality::High;
  rt::RenderOptions options;
  options.aovs.id = true;
  const rt::RenderResult want = rt::render(s, rt::EmbreeIntersector(s, sah), options);
  for (const int threads : {1, 3}) {  // the Morton build and the render on each count
    SCOPED_TRACE(threads);
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, size_t(threads));
    morton.threads = threads;
    const rt::RenderResult got = rt::render(s, rt::EmbreeIntersector(s, morton), options);
    int differ = 0, placements = 0;
    for (int y = 0; y < got.image.height; ++y)
      for (int x = 0; x < got.image.width; ++x) {
        differ += std::memcmp(&got.image.at(x, y), &want.image.at(x, y), sizeof(Color)) != 0 ||
                  got.aovs.at(x, y).id != want.aovs.at(x, y).id;
        const uint32_t id = got.aovs.at(x, y).id;
        placements += id >= s.instances.front().objectId && id <= s.instances.back().objectId;
      }
    EXPECT_EQ(differ, 0);
    EXPECT_GT(placements, 64 * 48 / 8);  // the placements fill much of the view (620 pixels)
  }
}
