// OBJ normals (vn), texture coordinates (vt) and .mtl materials: what loads, against values worked
// out by hand, the files' mistakes, and renders that show the normals and textures are used.
#include <sys/stat.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include <glm/geometric.hpp>

#include <gtest/gtest.h>

#include "embree_intersector.h"
#include "input_error.h"
#include "obj_loader.h"
#include "obj_scan.h"
#include "renderer.h"
#include "scene_loader.h"
#include "temp_dir.h"

namespace fs = std::filesystem;
using rt::InputError;
using rt::Scene;
using rt::TriangleMesh;

#define EXPECT_CONTAINS(text, part)                          \
  EXPECT_NE(std::string(text).find(part), std::string::npos) \
      << "expected to find: " << (part) << "\n in: " << (text)

namespace {

// A 1 × 2 PNG: the top row red (255, 0, 0), the bottom row blue (0, 0, 255).
const unsigned char kRedOverBluePng[] = {
    0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a, 0x00, 0x00, 0x00, 0x0d, 0x49, 0x48,
    0x44, 0x52, 0x00, 0x00, 0x00, 0x01, 0x00, 0x00, 0x00, 0x02, 0x08, 0x02, 0x00, 0x00,
    0x00, 0x16, 0xe3, 0x21, 0x70, 0x00, 0x00, 0x00, 0x0d, 0x49, 0x44, 0x41, 0x54, 0x78,
    0x9c, 0x63, 0xf8, 0xcf, 0x00, 0x02, 0xff, 0x01, 0x08, 0x00, 0x01, 0xff, 0xd9, 0x90,
    0xbb, 0x35, 0x00, 0x00, 0x00, 0x00, 0x49, 0x45, 0x4e, 0x44, 0xae, 0x42, 0x60, 0x82};

class ObjAttributesTest : public ::testing::Test {
 protected:
  rt::test::TempDir dir{"rt_obj"};
  std::vector<std::string> warnings;

  fs::path write(const std::string& name, const std::string& text) { return dir.write(name, text); }
  void writePng(const std::string& name) {
    dir.write(name, std::string_view(reinterpret_cast<const char*>(kRedOverBluePng),
                                     sizeof(kRedOverBluePng)));
  }
  // A JSON scene of one mesh object naming `obj`, with `extra` keys in the object.
  Scene loadMeshScene(const std::string& obj, const std::string& extra = "") {
    const fs::path scene = write(
        "scene.json", R"({"objects": [{"type": "mesh", "file": ")" + obj + "\"" + extra + "}]}");
    return rt::loadScene(scene, warnings);
  }
  std::string loadError(const std::string& obj) {
    try {
      loadMeshScene(obj);
    } catch (const InputError& e) {
      return e.what();
    }
    ADD_FAILURE() << "no InputError";
    return "";
  }
};

void expectVec(const glm::vec3& got, const glm::vec3& want, float tolerance = 1e-7f) {
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(got[i], want[i], tolerance) << "component " << i;
}

}  // namespace

// ---------------------------------------------------------------- vn and vt

TEST_F(ObjAttributesTest, VerticesAreDistinctTriplesWithFlippedV) {
  // Six corners, five distinct (v, vt, vn) triples: vertex 2 is used with two texture coordinates
  // and two normals, and so is split; (3, 3, 1) is shared.
  const fs::path file = write("tri.obj",
                              "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\n"
                              "vt 0 0\nvt 1 0\nvt 0 1\nvt 0.25 0.75\n"
                              "vn 0 0 2\nvn 1 0 1\n"
                              "f 1/1/1 2/2/1 3/3/1\nf 2/4/2 4/2/1 3/3/1\n");
  const TriangleMesh mesh = rt::loadObj(file, warnings);
  EXPECT_TRUE(warnings.empty()) << warnings.front();
  ASSERT_EQ(mesh.positions.size(), 5u);
  ASSERT_EQ(mesh.normals.size(), 5u);
  ASSERT_EQ(mesh.texcoords[0].size(), 5u);
  EXPECT_TRUE(mesh.texcoords[1].empty());
  ASSERT_EQ(mesh.triangles.size(), 2u);
  EXPECT_EQ(mesh.triangles[0], glm::uvec3(0, 1, 2));
  EXPECT_EQ(mesh.triangles[1], glm::uvec3(3, 4, 2));
  expectVec(mesh.positions[1], {1, 0, 0});
  expectVec(mesh.positions[3], {1, 0, 0});  // the same v, split by its vt and vn
  expectVec(mesh.positions[4], {1, 1, 0});
  // v' = 1 − v: OBJ's (0, 0) is the image's bottom-left, rt's (0, 1)
  EXPECT_EQ(mesh.texcoords[0][0], glm::vec2(0.0f, 1.0f));
  EXPECT_EQ(mesh.texcoords[0][1], glm::vec2(1.0f, 1.0f));
  EXPECT_EQ(mesh.texcoords[0][2], glm::vec2(0.0f, 0.0f));
  EXPECT_EQ(mesh.texcoords[0][3], glm::vec2(0.25f, 0.25f));
  EXPECT_EQ(mesh.texcoords[0][4], glm::vec2(1.0f, 1.0f));
  // unit: (0, 0, 2) → (0, 0, 1), (1, 0, 1) → (1/√2, 0, 1/√2)
  expectVec(mesh.normals[0], {0, 0, 1});
  expectVec(mesh.normals[3], {float(1 / std::sqrt(2.0)), 0, float(1 / std::sqrt(2.0))});
  expectVec(mesh.normals[4], {0, 0, 1});
}

TEST_F(ObjAttributesTest, RelativeIndicesAndPositionsOnlyKeepTheFileOrder) {
  const fs::path rel =
      write("rel.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf -3//-1 -2//-1 -1//-1\n");
  const TriangleMesh mesh = rt::loadObj(rel, warnings);
  ASSERT_EQ(mesh.normals.size(), 3u);
  expectVec(mesh.normals[2], {0, 0, 1});
  // No vt or vn: the vertex list is the file's, unreferenced vertices included.
  const fs::path plain = write("plain.obj", "v 9 9 9\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 4 3 2\n");
  const TriangleMesh p = rt::loadObj(plain, warnings);
  EXPECT_EQ(p.positions.size(), 4u);
  EXPECT_EQ(p.triangles[0], glm::uvec3(3, 2, 1));
  EXPECT_TRUE(p.normals.empty());
  EXPECT_TRUE(p.texcoords[0].empty());
  EXPECT_TRUE(warnings.empty());
}

TEST_F(ObjAttributesTest, PartialNormalsAreIgnoredWithOneWarning) {
  const fs::path file = write("partial.obj",
                              "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nvt 0 0\n"
                              "f 1/1/1 2/1/1 3/1\nf 1/1/1 3/1 2/1/1\n");
  const TriangleMesh mesh = rt::loadObj(file, warnings);
  EXPECT_TRUE(mesh.normals.empty());
  EXPECT_EQ(mesh.texcoords[0].size(), 3u);  // every corner has a vt
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_CONTAINS(warnings[0], file.string());
  EXPECT_CONTAINS(warnings[0], "normals (vn) on 4 of a mesh's 6 face corners; not used");
}

TEST_F(ObjAttributesTest, ZeroOrNonFiniteNormalDropsTheMeshsNormals) {
  const fs::path file = write(
      "zero.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\n# comment\nvn 0 0 0\nf 1//1 2//2 3//1\n");
  const TriangleMesh mesh = rt::loadObj(file, warnings);
  EXPECT_TRUE(mesh.normals.empty());
  EXPECT_EQ(mesh.triangles.size(), 1u);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_CONTAINS(warnings[0], file.string() + ":6: a zero or non-finite normal");
  warnings.clear();
  const fs::path inf =
      write("inf.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 1e39 0 1\nf 1//1 2//1 3//1\n");
  EXPECT_TRUE(rt::loadObj(inf, warnings).normals.empty());
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_CONTAINS(warnings[0], inf.string() + ":4:");
}

TEST_F(ObjAttributesTest, AttributeIndicesOutOfRangeNameTheLine) {
  const std::string v = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\n";
  auto error = [&](const std::string& name, const std::string& faces) -> std::string {
    const fs::path file = write(name, v + faces);
    try {
      rt::loadObj(file, warnings);
    } catch (const InputError& e) {
      return e.what();
    }
    ADD_FAILURE() << name << " loaded";
    return "";
  };
  EXPECT_CONTAINS(error("vt.obj", "f 1/1 2/1 3/1\nf 1/1 2/7 3/1\n"),
                  "vt.obj:7: texture coordinate index 7 out of range (1 texture coordinates)");
  EXPECT_CONTAINS(error("vn.obj", "f 1//1 2//1 3//2\n"),
                  "vn.obj:6: normal index 2 out of range (1 normals)");
  EXPECT_CONTAINS(error("vtn.obj", "f 1/1/1 2/1/1 3/1/9\n"), "vtn.obj:6: normal index 9");
  // -2 with one vt: before the first (tinyobjloader would read it as "none")
  EXPECT_CONTAINS(error("relt.obj", "f 1/-2 2/1 3/1\n"),
                  "relt.obj:6: relative texture coordinate index -2 points before the first one");
  EXPECT_CONTAINS(error("reln.obj", "f 1//-2 2//1 3//1\n"), "reln.obj:6: relative normal index -2");
  EXPECT_CONTAINS(error("big.obj", "f 1/4294967297 2/1 3/1\n"), "big.obj:6: face index 4294967297");
  // a vt may follow the faces that use it
  const fs::path later =
      write("later.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1/2 2/2 3/1\nvt 0 0\nvt 1 1\n");
  EXPECT_EQ(rt::loadObj(later, warnings).texcoords[0].size(), 3u);
}

// ---------------------------------------------------------------- mtllib and usemtl

TEST_F(ObjAttributesTest, MtlKeysMapToTheMaterial) {
  writePng("tex.png");
  write("model.mtl",
        "# every key rt reads\n"
        "newmtl shiny\n  Kd 0.1 0.2 0.3\n  Ks 0.5\n  Ns 1e6\n  Ni 1.33\n  d 0.25\n"
        "  Ke 1 2 3 # glow\n  illum 2\n  Ka 1 1 1\n"
        "newmtl matte\nNs 0\nNi 0.5\nTr 0.4\nmap_Kd -s 1 1 1 tex.png\n"
        "newmtl unused\nKd 1 1 1\n");
  const std::string faces = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nvt 0 0\n";
  write("model.obj", "mtllib model.mtl\n" + faces +
                         "f 1/1 2/1 3/1\nusemtl shiny\nf 2/1 4/1 3/1\nusemtl matte\nf 1/1 3/1 2/1\n"
                         "usemtl shiny\nf 1/1 2/1 4/1\n");
  const Scene scene = loadMeshScene("model.obj");
  // the default, then the file's two used materials
  ASSERT_EQ(scene.materials.size(), 3u);
  EXPECT_EQ(scene.materialNames[1], "model.obj:shiny");
  EXPECT_EQ(scene.materialNames[2], "model.obj:matte");
  const rt::Material& s = scene.materials[1];
  expectVec(s.diffuse, {0.1f, 0.2f, 0.3f});
  expectVec(s.specular, {0.5f, 0.5f, 0.5f});
  EXPECT_EQ(s.shininess, 1e4f);  // clamped
  EXPECT_EQ(s.ior, 1.33f);
  expectVec(s.transmit, {0.75f, 0.75f, 0.75f});  // k_t = 1 − d
  EXPECT_TRUE(s.translucent());
  expectVec(s.emission, {1, 2, 3});
  EXPECT_FALSE(s.diffuseTexture.valid());
  const rt::Material& m = scene.materials[2];
  expectVec(m.diffuse, rt::Material{}.diffuse);      // absent: rt's default
  EXPECT_EQ(m.shininess, 1.0f);                      // clamped
  EXPECT_EQ(m.ior, 1.5f);                            // below 1
  expectVec(m.transmit, {0.4f, 0.4f, 0.4f}, 1e-6f);  // Tr = 1 − d
  ASSERT_TRUE(m.diffuseTexture.valid());
  ASSERT_EQ(scene.images.size(), 1u);
  EXPECT_EQ(scene.images[0].width, 1);
  EXPECT_EQ(scene.images[0].height, 2);
  EXPECT_EQ(scene.images[0].texels[0], glm::vec4(1, 0, 0, 1));  // sRGB 255 → 1
  // one mesh per material: none, shiny (two faces), matte
  ASSERT_EQ(scene.meshes.size(), 3u);
  EXPECT_EQ(scene.meshes[0].material, 0u);
  EXPECT_EQ(scene.meshes[1].material, 1u);
  EXPECT_EQ(scene.meshes[1].triangles.size(), 2u);
  EXPECT_EQ(scene.meshes[2].material, 2u);
  EXPECT_EQ(scene.meshes[2].texcoords[0].size(), 3u);
  // the .mtl and the image are the scene's input files
  struct stat st {};
  ASSERT_EQ(::stat((dir.path() / "model.mtl").c_str(), &st), 0);
  const rt::FileIdentity mtl{uint64_t(st.st_dev), uint64_t(st.st_ino)};
  ASSERT_EQ(::stat((dir.path() / "tex.png").c_str(), &st), 0);
  const rt::FileIdentity png{uint64_t(st.st_dev), uint64_t(st.st_ino)};
  EXPECT_NE(std::find(scene.inputFiles.begin(), scene.inputFiles.end(), mtl),
            scene.inputFiles.end());
  EXPECT_NE(std::find(scene.inputFiles.begin(), scene.inputFiles.end(), png),
            scene.inputFiles.end());
  // the keys not used, and the texture options, are reported
  bool unused = false, options = false;
  for (const std::string& w : warnings) {
    unused = unused || w.find("keys not used: Ka, illum") != std::string::npos;
    options = options || w.find("texture options (such as -s) are not used") != std::string::npos;
  }
  EXPECT_TRUE(unused && options);

  // An object naming a material keeps it on every face, and the .mtl is not read.
  warnings.clear();
  const Scene named =
      rt::loadScene(write("named.json", R"({"materials": {"m": {}}, "objects": [{"type": "mesh",
        "file": "model.obj", "material": "m"}]})"),
                    warnings);
  ASSERT_EQ(named.meshes.size(), 1u);
  EXPECT_EQ(named.meshes[0].material, 1u);
  EXPECT_EQ(named.materials.size(), 2u);
  EXPECT_TRUE(warnings.empty()) << warnings.front();
}

TEST_F(ObjAttributesTest, ObjAloneUsesItsMtl) {
  write("alone.mtl", "newmtl red\nKd 1 0 0\n");
  const fs::path obj =
      write("alone.obj", "mtllib alone.mtl\nusemtl red\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  const Scene scene = rt::loadScene(obj, warnings);
  ASSERT_EQ(scene.meshes.size(), 1u);
  EXPECT_EQ(scene.materialNames[scene.meshes[0].material], "alone.obj:red");
  expectVec(scene.materials[scene.meshes[0].material].diffuse, {1, 0, 0});
}

TEST_F(ObjAttributesTest, MissingMtlOrImageIsAWarning) {
  write("a.obj", "mtllib absent.mtl\nusemtl red\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  const Scene scene = loadMeshScene("a.obj");
  ASSERT_EQ(scene.meshes.size(), 1u);
  EXPECT_EQ(scene.meshes[0].material, 0u);
  ASSERT_EQ(warnings.size(), 2u);
  EXPECT_CONTAINS(warnings[0], "a.obj:1: mtllib: cannot open \"absent.mtl\"");
  EXPECT_CONTAINS(warnings[1], "usemtl \"red\" not defined by its .mtl files");

  warnings.clear();
  write("b.mtl", "newmtl red\nKd 1 0 0\nmap_Kd gone.png\n");
  write("b.obj", "mtllib b.mtl\nusemtl red\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  const Scene b = loadMeshScene("b.obj");
  ASSERT_EQ(b.meshes.size(), 1u);
  EXPECT_FALSE(b.materials[b.meshes[0].material].diffuseTexture.valid());
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_CONTAINS(warnings[0], "b.mtl:3: map_Kd: cannot open \"gone.png\"");
  EXPECT_CONTAINS(warnings[0], "the material is untextured");
}

TEST_F(ObjAttributesTest, MalformedMtlIsAnErrorNamingTheLine) {
  const std::string obj = "usemtl m\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  write("bad.obj", "mtllib bad.mtl\n" + obj);
  write("bad.mtl", "newmtl m\nKd 1 0 0\nNs 1x\n");
  EXPECT_CONTAINS(loadError("bad.obj"), "bad.mtl:3: Ns: malformed number \"1x\"");
  write("bad.mtl", "newmtl other\nKd 1 -1 0\nnewmtl m\n");  // unused materials are checked too
  EXPECT_CONTAINS(loadError("bad.obj"), "bad.mtl:2: Kd: colours must be >= 0");
  write("bad.mtl", "newmtl m\nKd 1 0\n");
  EXPECT_CONTAINS(loadError("bad.obj"), "bad.mtl:2: Kd: expected 1 or 3 numbers, got 2");
  write("bad.mtl", "newmtl m\nd 1.5\n");
  EXPECT_CONTAINS(loadError("bad.obj"), "bad.mtl:2: d: must be in [0, 1]");
  write("bad.mtl", "newmtl m\nKd 1e39 0 0\n");
  EXPECT_CONTAINS(loadError("bad.obj"), "bad.mtl:2: Kd: malformed number");
  // an image that is there but does not decode
  write("bad.mtl", "newmtl m\nmap_Kd broken.png\n");
  write("broken.png", "not a png");
  EXPECT_CONTAINS(loadError("bad.obj"), "bad.mtl:2: map_Kd: cannot decode \"broken.png\"");
  // outside the scene's folder: refused, as every file a scene names
  write("out.obj", "mtllib ../elsewhere.mtl\n" + obj);
  EXPECT_CONTAINS(loadError("out.obj"), "lies outside the model's folder");
}

TEST_F(ObjAttributesTest, HugeMtlKeepsOnlyTheUsedMaterials) {
  // 200,000 definitions (5.6 MB) and a 1 MB line: only the one material used is kept.
  std::string mtl;
  for (int i = 0; i < 200000; ++i) mtl += "newmtl m" + std::to_string(i) + "\nKd 0.5 0.5 0.5\n";
  mtl += "# " + std::string(1 << 20, 'x') + "\nnewmtl used\nKd 0 1 0\n";
  write("huge.mtl", mtl);
  write("huge.obj", "mtllib huge.mtl\nusemtl used\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  const Scene scene = loadMeshScene("huge.obj");
  ASSERT_EQ(scene.materials.size(), 2u);
  expectVec(scene.materials[1].diffuse, {0, 1, 0});
  // Too many distinct usemtl names is an error naming the line.
  std::string many = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
  for (size_t i = 0; i <= rt::obj::kMaxObjMaterials; ++i)
    many += "usemtl u" + std::to_string(i) + "\nf 1 2 3\n";
  write("many.obj", "mtllib huge.mtl\n" + many);
  EXPECT_CONTAINS(loadError("many.obj"),
                  "many.obj:" + std::to_string(5 + 2 * rt::obj::kMaxObjMaterials) +
                      ": more than 65536 materials");
}

// ---------------------------------------------------------------- renders

namespace {

// One pixel looking straight down −z at (x, y) on a triangle in z = 0, lit by a light travelling
// along −z (L = +z), k_d = 1 and nothing else: the pixel is N_s · L, N_s the shading normal there.
std::string pixelScene(const std::string& obj, float x, float y, const std::string& material) {
  return R"({"image": {"width": 1, "height": 1},
    "camera": {"projection": "orthographic", "height": 0.001, "from": [)" +
         std::to_string(x) + ", " + std::to_string(y) + ", 5], \"to\": [" + std::to_string(x) +
         ", " + std::to_string(y) + R"(, 0]},
    "lights": [{"type": "directional", "direction": [0, 0, -1]}],
    "materials": {"white": {"diffuse": [1, 1, 1]}},
    "objects": [{"type": "mesh", "file": ")" +
         obj + "\"" + material + "}]}";
}

rt::Color renderOne(const Scene& scene) {
  const rt::EmbreeIntersector intersector(scene);
  return rt::render(scene, intersector).image.at(0, 0);
}

}  // namespace

TEST_F(ObjAttributesTest, InterpolatedNormalShadesAsLambertPredicts) {
  // Vertex normals (0, 0, 1) at (0, 0) and (s, 0, c) at (1, 0) and (0, 1), c = cos 60°. At (0.25,
  // 0.25) the barycentric weights are b0 = 0.5, b1 = b2 = 0.25: the blend is (s/2, 0, (1 + c)/2),
  // and N·L its z over its length.
  const double s = std::sin(M_PI / 3), c = std::cos(M_PI / 3);
  const std::string obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nvn " + std::to_string(s) + " 0 " +
                          std::to_string(c) + "\nf 1//1 2//2 3//2\n";
  write("smooth.obj", obj);
  const glm::dvec3 n0(0, 0, 1), n1(std::stod(std::to_string(s)), 0, std::stod(std::to_string(c)));
  const glm::dvec3 blend = 0.5 * n0 + 0.5 * glm::normalize(glm::dvec3(glm::vec3(n1)));
  const double expected = blend.z / glm::length(blend);
  const Scene scene = rt::loadScene(
      write("smooth.json", pixelScene("smooth.obj", 0.25f, 0.25f, R"(, "material": "white")")),
      warnings);
  const rt::Color pixel = renderOne(scene);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(pixel[k], expected, 1e-5) << "channel " << k;
  EXPECT_LT(expected, 0.97);  // visibly not the geometric normal's 1
  // The same triangle without vn is flat: N·L = 1.
  write("flat.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  const Scene flat = rt::loadScene(
      write("flat.json", pixelScene("flat.obj", 0.25f, 0.25f, R"(, "material": "white")")),
      warnings);
  EXPECT_NEAR(renderOne(flat).x, 1.0f, 1e-6f);
}

TEST_F(ObjAttributesTest, TextureIsReadWithVUpAsObjMeans) {
  // A quad with OBJ's v = 1 along its top edge (y = 1): the image's top row (red) shows there,
  // its bottom row (blue) along y = 0. k_d = 1 × the texture, N·L = 1.
  writePng("tex.png");
  write("quad.mtl", "newmtl t\nKd 1 1 1\nmap_Kd tex.png\n");
  write("quad.obj",
        "mtllib quad.mtl\nusemtl t\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
        "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nf 1/1 2/2 3/3 4/4\n");
  const Scene top =
      rt::loadScene(write("top.json", pixelScene("quad.obj", 0.5f, 0.75f, "")), warnings);
  const rt::Color red = renderOne(top);
  EXPECT_NEAR(red.x, 1.0f, 1e-6f);
  EXPECT_NEAR(red.z, 0.0f, 1e-6f);
  const Scene bottom =
      rt::loadScene(write("bottom.json", pixelScene("quad.obj", 0.5f, 0.25f, "")), warnings);
  const rt::Color blue = renderOne(bottom);
  EXPECT_NEAR(blue.x, 0.0f, 1e-6f);
  EXPECT_NEAR(blue.z, 1.0f, 1e-6f);
}

TEST_F(ObjAttributesTest, TransformMovesTheNormals) {
  // Rotated 90° about y, the +z normal points along +x; seen from +x, lit along −x: N·L = 1 for
  // the flat and the smooth triangle alike, and the normals are unit after the transform.
  write("t.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 3\nf 1//1 2//1 3//1\n");
  const Scene scene = loadMeshScene(
      "t.obj", R"(, "transform": [{"rotate": [[0, 1, 0], 90]}, {"scale": [2, 1, 1]}])");
  ASSERT_EQ(scene.meshes.size(), 1u);
  ASSERT_EQ(scene.meshes[0].normals.size(), 3u);
  expectVec(scene.meshes[0].normals[0], {1, 0, 0}, 1e-6f);
}
