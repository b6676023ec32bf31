// The MikkTSpace tangent generator: analytic planes, curved meshes, the reference mikktspace.c
// (recorded through pymikktspace in tests/reference/), and the TANGENT data a MikkTSpace exporter
// wrote into Khronos' NormalTangentMirrorTest.
#include "tangent_space.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>
#include <tiny_gltf.h>
#include <glm/geometric.hpp>
#include <glm/mat2x2.hpp>
#include <nlohmann/json.hpp>

namespace fs = std::filesystem;
using rt::generateTangents;

namespace {

struct TestMesh {
  std::vector<glm::vec3> positions, normals;
  std::vector<glm::vec2> uvs;
  std::vector<glm::uvec3> triangles;

  std::vector<glm::vec4> tangents() const {
    return generateTangents(positions, normals, uvs, triangles);
  }
  glm::vec3 normalAt(size_t corner) const { return normals[triangles[corner / 3][corner % 3]]; }
};

// The angle between two directions in degrees, in double (atan2 is accurate near 0 and 180°).
double angleDegrees(glm::vec3 a, glm::vec3 b) {
  const glm::dvec3 x(a), y(b);
  return 180.0 / std::numbers::pi * std::atan2(glm::length(glm::cross(x, y)), glm::dot(x, y));
}

// An n×n grid over [0, 1]², mapped to 3D by `place` and to uv by `uvOf`; normals by `normalOf`.
template <class Place, class Uv, class Normal>
TestMesh grid(int n, Place place, Uv uvOf, Normal normalOf) {
  TestMesh m;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      const glm::vec2 st(float(i) / float(n), float(j) / float(n));
      m.positions.push_back(place(st));
      m.normals.push_back(glm::normalize(normalOf(st)));
      m.uvs.push_back(uvOf(st));
    }
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const uint32_t a = j * (n + 1) + i, b = a + 1, c = a + n + 1, d = c + 1;
      m.triangles.push_back({a, b, d});  // counter-clockwise seen from +s×+t
      m.triangles.push_back({a, d, c});
    }
  return m;
}

// A plane through o spanned by unit e1, e2 (normal e1 × e2), with uv = M·(s, t) + c.
struct PlaneMapping {
  glm::mat2 M;  // columns: ∂uv/∂s, ∂uv/∂t
  const char* name;
};

}  // namespace

// On a plane every triangle has the same ∂p/∂u, so MikkTSpace must give it exactly, up to
// rounding: uvs rounded to float (3e-8 at |uv| ~ 1) over uv differences of ~0.05 between a
// 1/16-grid's corners are ~1e-6 relative each, and eq. 18's cross terms and M's conditioning
// (up to ~3 here) make that a few 1e-6 rad (measured: 2.2e-6 rad, 1.3e-4°). 1e-3° is 1.7e-5 rad.
TEST(TangentSpace, PlaneGivesTheAnalyticTangentAndSign) {
  const glm::vec3 o(0.3f, -1.2f, 2.0f);
  const glm::vec3 e1 = glm::normalize(glm::vec3(1.0f, 0.5f, -0.25f));
  const glm::vec3 e2 = glm::normalize(glm::cross(glm::vec3(0.2f, 0.1f, 1.0f), e1));
  const glm::vec3 n = glm::cross(e1, e2);
  const float c30 = std::sqrt(3.0f) / 2, s30 = 0.5f;
  const PlaneMapping mappings[] = {
      {glm::mat2(1, 0, 0, -1), "glTF's usual: u along s, v down the image (w = +1)"},
      {glm::mat2(0.8f * c30, -0.8f * s30, -1.3f * s30, -1.3f * c30), "rotated 30°, scaled"},
      {glm::mat2(-1, 0, 0, -1), "mirrored in u (w = -1)"},
      {glm::mat2(1, 0, 0, 1), "mirrored in v (w = -1)"},
      {glm::mat2(0.5f, 0.7f, -0.9f, 0.2f), "sheared, mirrored"},
  };
  for (const PlaneMapping& mapping : mappings) {
    SCOPED_TRACE(mapping.name);
    const TestMesh m = grid(
        16, [&](glm::vec2 st) { return o + 2.0f * st.x * e1 + 2.0f * st.y * e2; },
        [&](glm::vec2 st) { return mapping.M * st + glm::vec2(0.25f, 0.5f); },
        [&](glm::vec2) { return n; });
    // p = o + 2 (s e1 + t e2) and (s, t) = M⁻¹ (uv − c): ∂p/∂u and ∂p/∂v from M⁻¹'s columns
    const glm::mat2 inverse = glm::inverse(mapping.M);
    const glm::vec3 dpdu = 2.0f * (inverse[0][0] * e1 + inverse[0][1] * e2);
    const glm::vec3 dpdv = 2.0f * (inverse[1][0] * e1 + inverse[1][1] * e2);
    const glm::vec3 up = -dpdv;  // glTF's bitangent: up the image, v decreasing
    const float w = glm::dot(glm::cross(n, dpdu), up) > 0 ? 1.0f : -1.0f;
    EXPECT_EQ(w, glm::determinant(mapping.M) < 0 ? 1.0f : -1.0f);  // the same sign, argued twice
    const std::vector<glm::vec4> t = m.tangents();
    ASSERT_EQ(t.size(), 3 * m.triangles.size());
    double worst = 0;
    for (const glm::vec4& corner : t) {
      worst = std::max(worst, angleDegrees(glm::vec3(corner), dpdu));
      ASSERT_EQ(corner.w, w);
    }
    EXPECT_LT(worst, 1e-3);
  }
}

// Unit and orthogonal to the normal up to float rounding: the result is normalised and projected
// in float (a few ulps, ~3e-7 each); 1e-6 is three times that.
void expectUnitAndOrthogonal(const TestMesh& m, const std::vector<glm::vec4>& t) {
  ASSERT_EQ(t.size(), 3 * m.triangles.size());
  double lengthError = 0, dotError = 0;
  for (size_t c = 0; c < t.size(); ++c) {
    const glm::dvec3 tangent(t[c]);
    lengthError = std::max(lengthError, std::abs(glm::length(tangent) - 1.0));
    dotError = std::max(dotError, std::abs(glm::dot(tangent, glm::dvec3(m.normalAt(c)))));
    ASSERT_TRUE(t[c].w == 1.0f || t[c].w == -1.0f) << "corner " << c << " w " << t[c].w;
  }
  EXPECT_LT(lengthError, 1e-6);
  EXPECT_LT(dotError, 1e-6);
}

TestMesh uvSphere(int rings, int segments) {
  TestMesh m;
  const float pi = std::numbers::pi_v<float>;
  for (int r = 0; r <= rings; ++r)
    for (int s = 0; s <= segments; ++s) {  // the seam's column twice, at u = 0 and u = 1
      const float theta = pi * float(r) / float(rings), phi = 2 * pi * float(s) / float(segments);
      const glm::vec3 p(std::sin(theta) * std::cos(phi), std::cos(theta),
                        -std::sin(theta) * std::sin(phi));
      m.positions.push_back(p);
      m.normals.push_back(glm::normalize(p));
      m.uvs.push_back({float(s) / float(segments), float(r) / float(rings)});  // v = 0 at the top
    }
  for (int r = 0; r < rings; ++r)
    for (int s = 0; s < segments; ++s) {
      const uint32_t a = r * (segments + 1) + s, b = a + 1, c = a + segments + 1, d = c + 1;
      if (r > 0) m.triangles.push_back({a, c, b});
      if (r < rings - 1) m.triangles.push_back({b, c, d});
    }
  return m;
}

TEST(TangentSpace, SphereTangentsAreUnitOrthogonalAndAlongU) {
  const TestMesh m = uvSphere(32, 64);
  const std::vector<glm::vec4> t = m.tangents();
  expectUnitAndOrthogonal(m, t);
  // The mapping is not mirrored: w = +1 everywhere. Each triangle's ∂p/∂u is the direction of its
  // edge along a parallel (both ends share v), a chord off the parallel's direction ∂p/∂u ∝
  // (−sin φ, 0, −cos φ) at any of its corners by at most half a segment's angle, and less once
  // projected onto the tangent plane; the angle-weighted mean of such directions stays in that
  // cone (measured: 2.5° of the 2.8125° bound for 64 segments; away from the poles).
  double worst = 0;
  for (size_t c = 0; c < t.size(); ++c) {
    EXPECT_EQ(t[c].w, 1.0f) << "corner " << c;
    const glm::vec3 p = m.positions[m.triangles[c / 3][c % 3]];
    if (std::abs(p.y) > 0.9f) continue;
    worst = std::max(worst, angleDegrees(glm::vec3(t[c]), glm::vec3(p.z, 0.0f, -p.x)));
  }
  EXPECT_LT(worst, 180.0 / 64 + 1e-4);
}

TEST(TangentSpace, BumpyGridTangentsAreUnitAndOrthogonal) {
  const auto height = [](glm::vec2 st) { return 0.4f * std::sin(6 * st.x) * std::cos(5 * st.y); };
  const TestMesh m = grid(
      40, [&](glm::vec2 st) { return glm::vec3(st, height(st)); },
      [](glm::vec2 st) { return glm::vec2(st.x * st.x + 0.3f * st.y, 1.0f - st.y); },
      [&](glm::vec2 st) {
        const float h = 1e-3f;
        const float dx = (height(st + glm::vec2(h, 0)) - height(st - glm::vec2(h, 0))) / (2 * h);
        const float dy = (height(st + glm::vec2(0, h)) - height(st - glm::vec2(0, h))) / (2 * h);
        return glm::vec3(-dx, -dy, 1.0f);
      });
  expectUnitAndOrthogonal(m, m.tangents());
}

// MikkTSpace welds by value: the same mesh with every corner a vertex of its own gives the same.
TEST(TangentSpace, WeldsByValueNotByIndex) {
  const TestMesh indexed = uvSphere(8, 12);
  TestMesh split;
  for (const glm::uvec3& tri : indexed.triangles) {
    const uint32_t base = uint32_t(split.positions.size());
    for (int i = 0; i < 3; ++i) {
      split.positions.push_back(indexed.positions[tri[i]]);
      split.normals.push_back(indexed.normals[tri[i]]);
      split.uvs.push_back(indexed.uvs[tri[i]]);
    }
    split.triangles.push_back({base, base + 1, base + 2});
  }
  EXPECT_EQ(indexed.tangents(), split.tangents());
}

TEST(TangentSpace, HostileInput) {
  TestMesh m = uvSphere(4, 6);
  EXPECT_TRUE(generateTangents(m.positions, m.normals, m.uvs, {}).empty());
  std::vector<glm::uvec3> bad = m.triangles;
  bad[3].y = uint32_t(m.positions.size());
  EXPECT_THROW(generateTangents(m.positions, m.normals, m.uvs, bad), std::invalid_argument);
  bad[3].y = std::numeric_limits<uint32_t>::max();
  EXPECT_THROW(generateTangents(m.positions, m.normals, m.uvs, bad), std::invalid_argument);
  EXPECT_THROW(generateTangents(m.positions, std::span(m.normals).first(3), m.uvs, m.triangles),
               std::invalid_argument);
  // Non-finite values weld with nothing and give no tangent of their own; the rest stay sound.
  m.positions[5].x = std::numeric_limits<float>::quiet_NaN();
  m.uvs[9].y = std::numeric_limits<float>::infinity();
  const std::vector<glm::vec4> t = m.tangents();
  for (const glm::vec4& c : t) EXPECT_NEAR(glm::length(glm::vec3(c)), 1.0f, 1e-6f);
}

// A triangle without area or uv area still gets a unit tangent in its corners' tangent planes.
TEST(TangentSpace, DegenerateTrianglesGetPerpendicularTangents) {
  TestMesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {2, 0, 0}, {0, 0, 1}};
  m.normals = {{0, 0, 1}, {0, 0, 1}, {0, 0, 1}, {0, 0, 1}, {1, 0, 0}};
  m.uvs = {{0, 1}, {1, 1}, {0, 0}, {2, 1}, {0, 0}};
  m.triangles = {{0, 1, 2}, {0, 1, 1}, {0, 1, 3}, {1, 4, 4}};
  m.uvs.push_back({0.5f, 0.5f});
  m.positions.push_back({5, 5, 5});
  m.normals.push_back({1, 0, 0});
  m.triangles.push_back({5, 5, 5});  // a point: no group, MikkTSpace's (1, 0, 0) ⟂ made
  const std::vector<glm::vec4> t = m.tangents();
  expectUnitAndOrthogonal(m, t);
  EXPECT_LT(angleDegrees(glm::vec3(t[0]), {1, 0, 0}), 1e-4);
  EXPECT_EQ(t[3], t[0]);  // copied from the first good corner at vertex 0
}

// ---- against the reference mikktspace.c ----

// tests/reference/mikktspace_reference.py ran pymikktspace 0.3.0 (mikktspace.c) on these meshes.
// The algorithms are the same and sum in the same order, so only rt's final projection onto the
// tangent plane and normalisation separate them (a few float ulps, ~1e-5 degrees); 1e-3 degrees
// is a margin, and a grouping or weighting mistake moves tangents by degrees. Where mikktspace.c
// leaves its (1, 0, 0) default or a zero tangent (not in the tangent plane), rt's must be the
// default's projection or, if that vanishes, merely unit and perpendicular.
TEST(TangentSpace, MatchesReferenceMikkTSpace) {
  std::ifstream in(RT_SOURCE_DIR "/tests/reference/mikktspace_reference.json");
  ASSERT_TRUE(in) << "tests/reference/mikktspace_reference.json missing";
  const nlohmann::json doc = nlohmann::json::parse(in);
  double worstOverall = 0;
  size_t corners = 0;
  for (const nlohmann::json& mesh : doc["meshes"]) {
    SCOPED_TRACE(mesh["name"].get<std::string>());
    TestMesh m;
    const auto f = [&](const char* key) { return mesh[key].get<std::vector<double>>(); };
    const std::vector<double> p = f("positions"), n = f("normals"), uv = f("uvs"),
                              ref = f("tangents");
    for (size_t i = 0; i + 2 < p.size(); i += 3) {
      m.positions.emplace_back(float(p[i]), float(p[i + 1]), float(p[i + 2]));
      m.normals.emplace_back(float(n[i]), float(n[i + 1]), float(n[i + 2]));
    }
    for (size_t i = 0; i + 1 < uv.size(); i += 2)
      m.uvs.emplace_back(float(uv[i]), float(uv[i + 1]));
    const std::vector<uint32_t> idx = mesh["triangles"].get<std::vector<uint32_t>>();
    for (size_t i = 0; i + 2 < idx.size(); i += 3)
      m.triangles.push_back({idx[i], idx[i + 1], idx[i + 2]});
    const std::vector<glm::vec4> t = m.tangents();
    ASSERT_EQ(4 * t.size(), ref.size());
    double worst = 0;
    for (size_t c = 0; c < t.size(); ++c) {
      const glm::vec3 expected(float(ref[4 * c]), float(ref[4 * c + 1]), float(ref[4 * c + 2]));
      EXPECT_EQ(t[c].w, float(ref[4 * c + 3])) << "corner " << c;
      const glm::vec3 normal = glm::normalize(m.normalAt(c));
      const bool inPlane = std::abs(glm::length(expected) - 1.0f) < 1e-4f &&
                           std::abs(glm::dot(expected, normal)) < 1e-4f;
      if (inPlane) {
        worst = std::max(worst, angleDegrees(glm::vec3(t[c]), expected));
        continue;
      }
      const glm::vec3 projected = expected - glm::dot(expected, normal) * normal;
      if (glm::length(projected) > 1e-3f) {
        EXPECT_LT(angleDegrees(glm::vec3(t[c]), projected), 1e-3) << "corner " << c;
      }
    }
    expectUnitAndOrthogonal(m, t);
    EXPECT_LT(worst, 1e-3);
    worstOverall = std::max(worstOverall, worst);
    corners += t.size();
  }
  std::printf("against mikktspace.c (pymikktspace): %zu corners, largest angle %.3g degrees\n",
              corners, worstOverall);
}

// ---- against an exporter's MikkTSpace tangents ----

namespace {

template <class T>
std::vector<T> readAccessor(const tinygltf::Model& model, int index, int components) {
  const tinygltf::Accessor& a = model.accessors.at(size_t(index));
  const tinygltf::BufferView& view = model.bufferViews.at(size_t(a.bufferView));
  const std::vector<unsigned char>& data = model.buffers.at(size_t(view.buffer)).data;
  const size_t componentSize = tinygltf::GetComponentSizeInBytes(uint32_t(a.componentType));
  const size_t stride = view.byteStride ? view.byteStride : componentSize * size_t(components);
  std::vector<T> out;
  for (size_t i = 0; i < a.count; ++i)
    for (int k = 0; k < components; ++k) {
      const size_t at = view.byteOffset + a.byteOffset + i * stride + size_t(k) * componentSize;
      EXPECT_LE(at + componentSize, data.size());
      if (a.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT) {
        float x;
        std::memcpy(&x, &data[at], 4);
        out.push_back(T(x));
      } else if (a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT) {
        uint16_t x;
        std::memcpy(&x, &data[at], 2);
        out.push_back(T(x));
      } else if (a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT) {
        uint32_t x;
        std::memcpy(&x, &data[at], 4);
        out.push_back(T(x));
      } else {
        out.push_back(T(data[at]));
      }
    }
  return out;
}

double percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[std::min(v.size() - 1, size_t(q * double(v.size())))];
}

}  // namespace

// Khronos' NormalTangentMirrorTest came from Blender's exporter, which ran MikkTSpace on Blender's
// v-up uv: its TANGENT is the reference for the sign convention (running on glTF's v unflipped
// mismatches the sign of every corner). The exporter computed them from its own data before
// rounding them to float for the file, so only float rounding should separate the two: measured,
// median 8e-5° and p99 0.0017° (max 0.003°), no sign mismatch. The bounds are 10× those angles;
// w is a discrete function of the grouping, so any mismatch is a grouping difference.
TEST(TangentSpace, MatchesNormalTangentMirrorTest) {
  const fs::path file = fs::path(RT_SOURCE_DIR) /
                        "../shared/scenes-ext/khronos/NormalTangentMirrorTest/glTF-Binary/"
                        "NormalTangentMirrorTest.glb";
  if (!fs::exists(file)) {
    GTEST_SKIP() << "no " << file << " (the shared scenes-ext directory is absent)";
  }
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader([](tinygltf::Image*, const int, std::string*, std::string*, int, int,
                           const unsigned char*, int, void*) { return true; },
                        nullptr);
  tinygltf::Model model;
  std::string err, warn;
  ASSERT_TRUE(loader.LoadBinaryFromFile(&model, &err, &warn, file.string())) << err;
  std::vector<double> angles;
  size_t signMismatches = 0;
  for (const tinygltf::Mesh& mesh : model.meshes)
    for (const tinygltf::Primitive& prim : mesh.primitives) {
      ASSERT_TRUE(prim.attributes.count("TANGENT") && prim.indices >= 0);
      const auto p = readAccessor<float>(model, prim.attributes.at("POSITION"), 3);
      const auto n = readAccessor<float>(model, prim.attributes.at("NORMAL"), 3);
      const auto uv = readAccessor<float>(model, prim.attributes.at("TEXCOORD_0"), 2);
      const auto supplied = readAccessor<float>(model, prim.attributes.at("TANGENT"), 4);
      const auto idx = readAccessor<uint32_t>(model, prim.indices, 1);
      TestMesh m;
      for (size_t i = 0; i + 2 < p.size(); i += 3) {
        m.positions.emplace_back(p[i], p[i + 1], p[i + 2]);
        m.normals.emplace_back(n[i], n[i + 1], n[i + 2]);
      }
      for (size_t i = 0; i + 1 < uv.size(); i += 2) m.uvs.emplace_back(uv[i], uv[i + 1]);
      for (size_t i = 0; i + 2 < idx.size(); i += 3)
        m.triangles.push_back({idx[i], idx[i + 1], idx[i + 2]});
      const std::vector<glm::vec4> t = m.tangents();
      ASSERT_EQ(t.size(), idx.size());
      for (size_t c = 0; c < t.size(); ++c) {
        const size_t v = idx[c];
        const glm::vec3 expected(supplied[4 * v], supplied[4 * v + 1], supplied[4 * v + 2]);
        angles.push_back(angleDegrees(glm::vec3(t[c]), expected));
        if ((t[c].w > 0) != (supplied[4 * v + 3] > 0)) ++signMismatches;
      }
    }
  ASSERT_FALSE(angles.empty());
  const double median = percentile(angles, 0.5), p99 = percentile(angles, 0.99);
  const double mismatch = double(signMismatches) / double(angles.size());
  std::printf(
      "NormalTangentMirrorTest: %zu corners, angle to the supplied TANGENT: median %.4g°, "
      "p99 %.4g°, max %.4g°; w mismatches %zu (%.4g%%)\n",
      angles.size(), median, p99, percentile(angles, 1.0), signMismatches, 100 * mismatch);
  EXPECT_LT(median, 1e-3);
  EXPECT_LT(p99, 0.02);
  EXPECT_EQ(signMismatches, 0u);
}

// ---- cost ----

// Once, for the figure: a 1M-triangle bumpy grid (no wall-clock assertion on a shared machine).
TEST(TangentSpace, CostPerTriangle) {
  const auto height = [](glm::vec2 st) { return 0.1f * std::sin(40 * st.x) * std::cos(30 * st.y); };
  const TestMesh m = grid(
      708, [&](glm::vec2 st) { return glm::vec3(st, height(st)); },
      [](glm::vec2 st) { return glm::vec2(st.x, 1.0f - st.y); },
      [&](glm::vec2 st) {
        const glm::vec2 hx(1e-3f, 0), hy(0, 1e-3f);
        return glm::vec3(-(height(st + hx) - height(st - hx)) / 2e-3f,
                         -(height(st + hy) - height(st - hy)) / 2e-3f, 1.0f);
      });
  // CPU time beside wall time: on a machine shared with other builds the wall clock also counts
  // the time the test waited for a core.
  const std::clock_t cpuStart = std::clock();
  const auto start = std::chrono::steady_clock::now();
  const std::vector<glm::vec4> t = m.tangents();
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double cpu = double(std::clock() - cpuStart) / CLOCKS_PER_SEC;
  ASSERT_EQ(t.size(), 3 * m.triangles.size());
  const double perTriangle = 1e9 / double(m.triangles.size());
  std::printf(
      "generateTangents: %zu triangles, %zu vertices: %.3f s CPU (%.0f ns per triangle), "
      "%.3f s wall (%.0f ns per triangle)\n",
      m.triangles.size(), m.positions.size(), cpu, cpu * perTriangle, seconds,
      seconds * perTriangle);
}
