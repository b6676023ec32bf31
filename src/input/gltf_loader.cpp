// glTF 2.0 loader on tinygltf (parsing, data URIs, external and GLB buffers); everything that
// reads buffer bytes is ours and bounds-checked first.
//
// Material rule (glTF metallic-roughness → the Whitted material), with
//   base = baseColorFactor.rgb × baseColorTexture.rgb, α = baseColorFactor.a × baseColorTexture.a,
//   m = metallicFactor, r = roughnessFactor,
//   t = KHR_materials_transmission.transmissionFactor (0 when absent):
//   k_d = base · (1 − m) · (1 − t)          (× COLOR_0 per vertex)
//   k_s = 0.04 · (1 − m) + m · baseColorFactor   (dielectric F0 of 4 %, the base colour for metals;
//                                           not textured)
//   k_r = m · base                          (metals are mirrors tinted by their colour)
//   n   = clamp(2 / max(r⁴, 1e-4) − 2, 1, 1e4)   (the Beckmann-to-Phong match, α = r²)
//   k_e = emissiveFactor × emissiveTexture × KHR_materials_emissive_strength (1 when absent)
//   k_t = t, refracting with ior = KHR_materials_ior.ior (1.5 when absent)
//   KHR_materials_unlit: k_e = base (its texture and COLOR_0 too), every other term 0.
//   alphaMode MASK: a cut-out, hits where α < alphaCutoff do not count (coverage.h).
//   alphaMode BLEND: per hit, k_t = 1 − α·(1 − t), the other terms scaled by α, and ior = 1 so
//   that the see-through part passes straight on (surface_material.h).
//   Textures are evaluated per hit (texture coordinates interpolated by the barycentrics),
//   bilinear with the sampler's wrap modes and KHR_texture_transform; the images are decoded
//   before rendering. Normal, occlusion and metallic-roughness textures are not used (one
//   warning per file); with a metallicRoughnessTexture present, m = 0: the texture would scale
//   the factor, which is usually left at its default 1, and a dielectric reading is the likelier
//   surface.
//   A primitive without a material uses the glTF default (base 1, m = 1, r = 1): a mirror.
//
// Lights (KHR_lights_punctual): color × intensity × kLightScale, kLightScale = 1/π. The shader's
// diffuse term is k_d · E without the Lambertian 1/π, so with this scale a white diffuse
// surface under E lux (point and spot: candela / d², the inverse square without a clamp near
// the light; directional: lux) shows E/π, its luminance in cd/m²: display 1.0 is 1 nit. The
// Khronos and converted Cornell-box samples (a few to a few hundred candela at metre distances)
// land between 0.1 and 1; --exposure scales from there. `range` applies the spec's window
// clamp(1 − (d/range)⁴, 0, 1); spot cones the spec's smooth falloff. With no light in the file,
// a headlight: a point light at the camera, intensity 1, no falloff.
//
// Placement: a mesh placed by one node is baked into world space (a mirroring node reverses
// its winding); one placed by several nodes, or by EXT_mesh_gpu_instancing, is built once in
// object space and placed as instances (Scene::instances), one per node-primitive, each with
// its own object id.
#include "gltf_loader.h"

#include <malloc.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <numbers>
#include <optional>
#include <set>
#include <stdexcept>
#include <span>
#include <type_traits>

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/mat3x3.hpp>
#include <glm/mat4x4.hpp>
#include <glm/matrix.hpp>

#include <tiny_gltf.h>

#include "input_error.h"
#include "image_decoder.h"
#include "json_reader.h"
#include "mesh_validation.h"
#include "model_files.h"

namespace rt {
namespace {

namespace fs = std::filesystem;

constexpr float kLightScale = 1.0f / std::numbers::pi_v<float>;
// An accessor without a bufferView (zeros, maybe sparse) has no bytes to bound its count.
constexpr size_t kMaxUnbackedCount = size_t(1) << 24;
constexpr size_t kMaxPlacements = size_t(1) << 20;  // node visits: a DAG must not explode

// Extensions whose meaning we implement, or which only touch what this slice ignores.
const std::set<std::string> kSupported = {
    "KHR_lights_punctual",      "KHR_materials_emissive_strength", "KHR_materials_ior",
    "KHR_materials_transmission", "KHR_materials_unlit",            "KHR_mesh_quantization",
    "KHR_texture_transform",    "EXT_mesh_gpu_instancing",
};

std::string idx(const char* array, size_t i) { return std::string(array) + "[" + std::to_string(i) + "]"; }

struct Context {
  const tinygltf::Model& model;
  std::string file;
  std::vector<std::string>& warnings;

  [[noreturn]] void fail(const std::string& path, const std::string& reason) const {
    throw InputError(file + ": " + path + ": " + reason);
  }
  void warn(const std::string& message) const { warnings.push_back(file + ": " + message); }
};

int componentSize(int type) {
  switch (type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return 2;
    case TINYGLTF_COMPONENT_TYPE_INT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT: return 4;
    default: return 0;
  }
}

int componentCount(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR: return 1;
    case TINYGLTF_TYPE_VEC2: return 2;
    case TINYGLTF_TYPE_VEC3: return 3;
    case TINYGLTF_TYPE_VEC4: return 4;
    case TINYGLTF_TYPE_MAT2: return 4;
    case TINYGLTF_TYPE_MAT3: return 9;
    case TINYGLTF_TYPE_MAT4: return 16;
    default: return 0;
  }
}

// One component at p (little-endian, as glTF stores it), decoded per the spec: normalized
// integers by c / (2^(b−1) − 1) clamped at −1 (signed) or c / (2^b − 1); others as values.
double decode(const unsigned char* p, int type, bool normalized) {
  switch (type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
      int8_t c;
      std::memcpy(&c, p, 1);
      return normalized ? std::max(c / 127.0, -1.0) : c;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return normalized ? p[0] / 255.0 : p[0];
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
      int16_t c;
      std::memcpy(&c, p, 2);
      return normalized ? std::max(c / 32767.0, -1.0) : c;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      uint16_t c;
      std::memcpy(&c, p, 2);
      return normalized ? c / 65535.0 : c;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
      uint32_t c;
      std::memcpy(&c, p, 4);
      return c;
    }
    case TINYGLTF_COMPONENT_TYPE_INT: {
      int32_t c;
      std::memcpy(&c, p, 4);
      return c;
    }
    default: {
      float f;
      std::memcpy(&f, p, 4);
      return f;
    }
  }
}

// A component of C type Raw as the spec decodes it (normalised integers to [0, 1] or [−1, 1]).
template <class Raw>
double decodeAs(const unsigned char* p, bool normalized) {
  Raw c;
  std::memcpy(&c, p, sizeof c);
  if constexpr (std::is_floating_point_v<Raw>) {
    return c;
  } else {
    if (!normalized) return double(c);
    constexpr double top = double(std::numeric_limits<Raw>::max());
    if constexpr (std::is_signed_v<Raw>) return std::max(double(c) / top, -1.0);
    return double(c) / top;
  }
}

// Component k of element i: out holds n scalars per element, or one dvec3 (n = 3).
template <class Out>
void put(Out* out, size_t i, size_t k, size_t n, double v) {
  if constexpr (std::is_same_v<Out, glm::dvec3>) out[i][int(k)] = v;
  else out[i * n + k] = Out(v);
}
template <class Out>
constexpr size_t slotsPerElement(size_t n) {
  return std::is_same_v<Out, glm::dvec3> ? 1 : n;
}

// count elements of n components, `stride` bytes apart from `data`, decoded into out: decode()
// with its switch taken once per accessor instead of once per component.
template <class Raw, class Out>
void decodeRun(const unsigned char* data, size_t stride, size_t count, size_t n, bool normalized, Out* out) {
  for (size_t i = 0; i < count; ++i)
    for (size_t k = 0; k < n; ++k) put(out, i, k, n, decodeAs<Raw>(data + i * stride + k * sizeof(Raw), normalized));
}

// A checked window of bytes: `count` elements of `elementSize` bytes, `stride` apart.
struct ByteRange {
  const unsigned char* data = nullptr;
  size_t stride = 0;
};

template <class Out>
void decodeAll(const ByteRange& r, size_t count, size_t n, int componentType, bool normalized, Out* out) {
  switch (componentType) {
    case TINYGLTF_COMPONENT_TYPE_BYTE: return decodeRun<int8_t>(r.data, r.stride, count, n, normalized, out);
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return decodeRun<uint8_t>(r.data, r.stride, count, n, normalized, out);
    case TINYGLTF_COMPONENT_TYPE_SHORT: return decodeRun<int16_t>(r.data, r.stride, count, n, normalized, out);
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return decodeRun<uint16_t>(r.data, r.stride, count, n, normalized, out);
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: return decodeRun<uint32_t>(r.data, r.stride, count, n, false, out);
    case TINYGLTF_COMPONENT_TYPE_INT: return decodeRun<int32_t>(r.data, r.stride, count, n, false, out);
    default: return decodeRun<float>(r.data, r.stride, count, n, false, out);
  }
}

// Checks bufferView `viewIndex` lies in its buffer and that count elements of elementSize,
// stride apart from byte `offset` of the view, lie inside it; `path` names the referrer.
ByteRange checkedRange(const Context& c, const std::string& path, int viewIndex, size_t offset, size_t count,
                       size_t elementSize, size_t stride) {
  const auto& m = c.model;
  if (viewIndex < 0 || size_t(viewIndex) >= m.bufferViews.size())
    c.fail(path, "bufferView " + std::to_string(viewIndex) + " does not exist (" +
                     std::to_string(m.bufferViews.size()) + " buffer views)");
  const tinygltf::BufferView& view = m.bufferViews[size_t(viewIndex)];
  const std::string viewPath = idx("bufferViews", size_t(viewIndex));
  if (view.buffer < 0 || size_t(view.buffer) >= m.buffers.size())
    c.fail(viewPath, "buffer " + std::to_string(view.buffer) + " does not exist");
  const size_t bufferSize = m.buffers[size_t(view.buffer)].data.size();
  if (view.byteOffset > bufferSize || view.byteLength > bufferSize - view.byteOffset)
    c.fail(viewPath, "bytes [" + std::to_string(view.byteOffset) + ", +" + std::to_string(view.byteLength) +
                         ") run past the end of buffer " + std::to_string(view.buffer) + " (" +
                         std::to_string(bufferSize) + " bytes)");
  if (count > 0) {
    // offset + (count − 1)·stride + elementSize ≤ byteLength, without overflow.
    const size_t length = view.byteLength;
    bool fits = offset <= length && elementSize <= length - offset;
    if (fits && count > 1) {
      const size_t room = length - offset - elementSize;
      fits = stride == 0 || (count - 1) <= room / stride;
    }
    if (!fits)
      c.fail(path, std::to_string(count) + " elements of " + std::to_string(elementSize) + " bytes, stride " +
                       std::to_string(stride) + ", from byte " + std::to_string(offset) + " run past the end of " +
                       viewPath + " (" + std::to_string(length) + " bytes)");
  }
  return {m.buffers[size_t(view.buffer)].data.data() + view.byteOffset + offset, stride};
}

// Reads accessor `index`, all its components per element, sparse substitution applied.
// `types` lists the permitted element types, `allowed` the permitted component types.
// Out is double (n per element), uint32_t for indices (whose component types all fit it
// exactly), or glm::dvec3 for VEC3 attributes (one per element).
template <class Out = double>
std::vector<Out> readAccessor(const Context& c, int index, const std::string& referrer,
                              const std::vector<int>& types, const std::vector<int>& allowed) {
  const auto& m = c.model;
  if (index < 0 || size_t(index) >= m.accessors.size())
    c.fail(referrer, "accessor " + std::to_string(index) + " does not exist (" + std::to_string(m.accessors.size()) +
                         " accessors)");
  const tinygltf::Accessor& a = m.accessors[size_t(index)];
  const std::string path = idx("accessors", size_t(index));
  if (std::find(types.begin(), types.end(), a.type) == types.end())
    c.fail(path, "type " + std::to_string(a.type) + " not allowed for " + referrer);
  if (std::find(allowed.begin(), allowed.end(), a.componentType) == allowed.end())
    c.fail(path, "componentType " + std::to_string(a.componentType) + " not allowed for " + referrer);
  if (a.normalized && (a.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT ||
                       a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT || a.componentType == TINYGLTF_COMPONENT_TYPE_INT))
    c.fail(path, "normalized is only allowed for 8- and 16-bit components");
  const size_t n = size_t(componentCount(a.type));
  if (std::is_same_v<Out, glm::dvec3> && n != 3) throw std::logic_error("readAccessor<dvec3> on a non-VEC3 accessor");
  const size_t size = size_t(componentSize(a.componentType));
  const size_t elementSize = n * size;

  std::vector<Out> out;
  if (a.bufferView >= 0) {
    const auto viewIndex = size_t(a.bufferView);
    // The spec aligns each component to its size, in the view and in the buffer.
    if (a.byteOffset % size != 0)
      c.fail(path + ".byteOffset", std::to_string(a.byteOffset) + " is not a multiple of the component size " +
                                       std::to_string(size));
    if (viewIndex < m.bufferViews.size() && (m.bufferViews[viewIndex].byteOffset + a.byteOffset) % size != 0)
      c.fail(path, "bufferViews[" + std::to_string(viewIndex) + "].byteOffset + byteOffset = " +
                       std::to_string(m.bufferViews[viewIndex].byteOffset + a.byteOffset) +
                       " is not a multiple of the component size " + std::to_string(size));
    size_t stride = elementSize;
    if (viewIndex < m.bufferViews.size() && m.bufferViews[viewIndex].byteStride != 0) {
      stride = m.bufferViews[viewIndex].byteStride;
      if (stride % size != 0 || stride < elementSize)
        c.fail(idx("bufferViews", viewIndex), "byteStride " + std::to_string(stride) + " does not suit " + path);
    }
    const ByteRange r = checkedRange(c, path, a.bufferView, a.byteOffset, a.count, elementSize, stride);
    out.resize(a.count * slotsPerElement<Out>(n));
    decodeAll(r, a.count, n, a.componentType, a.normalized, out.data());
  } else {
    // Bounded in elements and in values: 2^24 MAT4 zeros would be 2 GiB of doubles.
    if (a.count > kMaxUnbackedCount || a.count * n > 3 * kMaxUnbackedCount)
      c.fail(path, "count " + std::to_string(a.count) + " without a bufferView exceeds " +
                       std::to_string(a.count > kMaxUnbackedCount ? kMaxUnbackedCount : 3 * kMaxUnbackedCount / n));
    out.assign(a.count * slotsPerElement<Out>(n), Out(0));
  }

  if (a.sparse.isSparse) {
    const std::string sp = path + ".sparse";
    if (a.sparse.count < 1 || size_t(a.sparse.count) > a.count)
      c.fail(sp, "count " + std::to_string(a.sparse.count) + " not in [1, " + std::to_string(a.count) + "]");
    const auto count = size_t(a.sparse.count);
    const int it = a.sparse.indices.componentType;
    if (it != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE && it != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
        it != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
      c.fail(sp + ".indices", "componentType " + std::to_string(it) + " is not an unsigned integer type");
    if (a.sparse.indices.byteOffset < 0 || a.sparse.values.byteOffset < 0) c.fail(sp, "negative byteOffset");
    const size_t isize = size_t(componentSize(it));
    if (size_t(a.sparse.indices.byteOffset) % isize != 0)
      c.fail(sp + ".indices.byteOffset", std::to_string(a.sparse.indices.byteOffset) +
                                             " is not a multiple of the component size " + std::to_string(isize));
    if (size_t(a.sparse.values.byteOffset) % size != 0)
      c.fail(sp + ".values.byteOffset", std::to_string(a.sparse.values.byteOffset) +
                                            " is not a multiple of the component size " + std::to_string(size));
    const ByteRange ir = checkedRange(c, sp + ".indices", a.sparse.indices.bufferView, size_t(a.sparse.indices.byteOffset),
                                      count, isize, isize);
    const ByteRange vr = checkedRange(c, sp + ".values", a.sparse.values.bufferView, size_t(a.sparse.values.byteOffset),
                                      count, elementSize, elementSize);
    for (size_t s = 0; s < count; ++s) {
      const auto target = size_t(decode(ir.data + s * isize, it, false));
      if (target >= a.count)
        c.fail(sp + ".indices", "index " + std::to_string(target) + " out of range (count " + std::to_string(a.count) + ")");
      for (size_t k = 0; k < n; ++k)
        put(out.data(), target, k, n, decode(vr.data + s * elementSize + k * size, a.componentType, a.normalized));
    }
  }
  return out;
}

size_t accessorCount(const Context& c, int index, const std::string& referrer) {
  if (index < 0 || size_t(index) >= c.model.accessors.size())
    c.fail(referrer, "accessor " + std::to_string(index) + " does not exist (" +
                         std::to_string(c.model.accessors.size()) + " accessors)");
  return c.model.accessors[size_t(index)].count;
}

const std::vector<int> kFloatAndQuantized = {TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_COMPONENT_TYPE_BYTE,
                                             TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_COMPONENT_TYPE_SHORT,
                                             TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT};

// One primitive's geometry in its mesh's space, decoded once however many nodes place it.
struct Geometry {
  std::vector<glm::dvec3> positions;
  std::vector<glm::dvec3> normals;  // empty or one per position
  std::vector<Color> colors;        // empty or one per position
  std::vector<glm::vec2> texcoords[2];  // each empty or one per position
  std::vector<glm::uvec3> triangles;
  bool badNormals = false;
};

Geometry readGeometry(const Context& c, size_t meshIndex, size_t primIndex) {
  const tinygltf::Primitive& prim = c.model.meshes[meshIndex].primitives[primIndex];
  const std::string path = idx("meshes", meshIndex) + "." + idx("primitives", primIndex);
  Geometry g;
  const auto pos = prim.attributes.find("POSITION");
  if (pos == prim.attributes.end()) c.fail(path + ".attributes", "no POSITION");
  const std::string posPath = path + ".attributes.POSITION";
  {
    g.positions = readAccessor<glm::dvec3>(c, pos->second, posPath, {TINYGLTF_TYPE_VEC3}, kFloatAndQuantized);
    if (g.positions.size() > UINT32_MAX) c.fail(posPath, "more than 2^32 vertices");
  }
  const size_t vertexCount = g.positions.size();

  if (const auto nor = prim.attributes.find("NORMAL"); nor != prim.attributes.end()) {
    const std::string np = path + ".attributes.NORMAL";
    if (accessorCount(c, nor->second, np) != vertexCount)
      c.fail(np, "count differs from POSITION's (" + std::to_string(vertexCount) + ")");
    g.normals = readAccessor<glm::dvec3>(c, nor->second, np, {TINYGLTF_TYPE_VEC3},
                                         {TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_COMPONENT_TYPE_BYTE,
                                          TINYGLTF_COMPONENT_TYPE_SHORT});
    for (const glm::dvec3& n : g.normals)
      if (!std::isfinite(n.x) || !std::isfinite(n.y) || !std::isfinite(n.z)) g.badNormals = true;
  }

  if (const auto col = prim.attributes.find("COLOR_0"); col != prim.attributes.end()) {
    const std::string cp = path + ".attributes.COLOR_0";
    if (accessorCount(c, col->second, cp) != vertexCount)
      c.fail(cp, "count differs from POSITION's (" + std::to_string(vertexCount) + ")");
    const int type = c.model.accessors[size_t(col->second)].type;
    const std::vector<double> v =
        readAccessor(c, col->second, cp, {TINYGLTF_TYPE_VEC3, TINYGLTF_TYPE_VEC4},
                     {TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT});
    const size_t n = type == TINYGLTF_TYPE_VEC4 ? 4 : 3;
    g.colors.resize(vertexCount);
    bool bad = false;
    for (size_t i = 0; i < vertexCount; ++i) {
      Color& out = g.colors[i];
      for (int k = 0; k < 3; ++k) {
        const double x = v[n * i + size_t(k)];
        if (!(x >= 0.0 && x <= 3.4e38)) bad = true;  // alpha (k = 3) ignored
        out[k] = float(x);
      }
    }
    if (bad) {
      c.warn(cp + ": negative or non-finite colours; COLOR_0 ignored");
      g.colors.clear();
    }
  }

  for (int set = 0; set < 2; ++set) {
    const std::string key = "TEXCOORD_" + std::to_string(set);
    const auto tc = prim.attributes.find(key);
    if (tc == prim.attributes.end()) continue;
    const std::string tp = path + ".attributes." + key;
    if (accessorCount(c, tc->second, tp) != vertexCount)
      c.fail(tp, "count differs from POSITION's (" + std::to_string(vertexCount) + ")");
    const std::vector<double> v = readAccessor(c, tc->second, tp, {TINYGLTF_TYPE_VEC2}, kFloatAndQuantized);
    auto& out = g.texcoords[set];
    out.resize(vertexCount);
    bool bad = false;
    for (size_t i = 0; i < vertexCount; ++i) {
      for (int k = 0; k < 2; ++k) {
        const double x = v[2 * i + size_t(k)];
        const bool usable = std::isfinite(x) && std::abs(x) <= 1e30;
        bad |= !usable;
        out[i][k] = usable ? float(x) : 0.0f;
      }
    }
    if (bad) c.warn(tp + ": non-finite texture coordinates replaced by 0");
  }

  // The vertex sequence, then triangles by mode.
  std::vector<uint32_t> seq;
  if (prim.indices >= 0) {
    const std::string ip = path + ".indices";
    seq = readAccessor<uint32_t>(c, prim.indices, ip, {TINYGLTF_TYPE_SCALAR},
                                 {TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT,
                                  TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT});
    if (c.model.accessors[size_t(prim.indices)].normalized) c.fail(idx("accessors", size_t(prim.indices)), "indices must not be normalized");
    for (size_t i = 0; i < seq.size(); ++i)
      if (seq[i] >= vertexCount)
        c.fail(ip, "index " + std::to_string(seq[i]) + " at " + std::to_string(i) + " out of range (" +
                       std::to_string(vertexCount) + " vertices)");
  } else {
    seq.resize(vertexCount);
    for (size_t i = 0; i < vertexCount; ++i) seq[i] = uint32_t(i);
  }

  const int mode = prim.mode < 0 ? TINYGLTF_MODE_TRIANGLES : prim.mode;
  if (mode == TINYGLTF_MODE_TRIANGLES) {
    g.triangles.reserve(seq.size() / 3);
    for (size_t i = 0; i + 2 < seq.size(); i += 3) g.triangles.emplace_back(seq[i], seq[i + 1], seq[i + 2]);
  } else if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
    // Spec: triangle i is {v_i, v_(i+1+i%2), v_(i+2−i%2)}: every other one reversed, one winding.
    for (size_t i = 0; i + 2 < seq.size(); ++i)
      g.triangles.emplace_back(seq[i], seq[i + 1 + i % 2], seq[i + 2 - i % 2]);
  } else if (mode == TINYGLTF_MODE_TRIANGLE_FAN) {
    // Spec: triangle i is {v_(i+1), v_(i+2), v_0}.
    for (size_t i = 0; i + 2 < seq.size(); ++i) g.triangles.emplace_back(seq[i + 1], seq[i + 2], seq[0]);
  }
  return g;
}

bool finite(const std::vector<double>& v) {
  return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
}

glm::dmat4 localMatrix(const Context& c, size_t nodeIndex) {
  const tinygltf::Node& node = c.model.nodes[nodeIndex];
  const std::string path = idx("nodes", nodeIndex);
  if (!node.matrix.empty()) {
    if (node.matrix.size() != 16) c.fail(path + ".matrix", "must have 16 numbers");
    if (!finite(node.matrix)) c.fail(path + ".matrix", "non-finite value");
    glm::dmat4 m;
    for (int col = 0; col < 4; ++col)
      for (int row = 0; row < 4; ++row) m[col][row] = node.matrix[size_t(col * 4 + row)];
    if (m[0][3] != 0.0 || m[1][3] != 0.0 || m[2][3] != 0.0 || m[3][3] != 1.0)
      c.fail(path + ".matrix", "not affine (last row must be 0 0 0 1)");
    return m;
  }
  glm::dmat4 t(1.0), r(1.0), s(1.0);
  if (!node.translation.empty()) {
    if (node.translation.size() != 3) c.fail(path + ".translation", "must have 3 numbers");
    if (!finite(node.translation)) c.fail(path + ".translation", "non-finite value");
    t[3] = glm::dvec4(node.translation[0], node.translation[1], node.translation[2], 1.0);
  }
  if (!node.rotation.empty()) {
    if (node.rotation.size() != 4) c.fail(path + ".rotation", "must have 4 numbers");
    if (!finite(node.rotation)) c.fail(path + ".rotation", "non-finite value");
    glm::dquat q(node.rotation[3], node.rotation[0], node.rotation[1], node.rotation[2]);
    const double length = glm::length(q);
    if (!(length > 0.0)) c.fail(path + ".rotation", "zero quaternion");
    r = glm::dmat4(glm::mat3_cast(q / length));
  }
  if (!node.scale.empty()) {
    if (node.scale.size() != 3) c.fail(path + ".scale", "must have 3 numbers");
    if (!finite(node.scale)) c.fail(path + ".scale", "non-finite value");
    s[0][0] = node.scale[0];
    s[1][1] = node.scale[1];
    s[2][2] = node.scale[2];
  }
  return t * r * s;
}

float positiveOr(const tinygltf::Value& object, const char* key, float fallback) {
  if (!object.IsObject() || !object.Has(key)) return fallback;
  const tinygltf::Value& v = object.Get(key);
  if (!v.IsNumber()) return fallback;
  const double x = v.GetNumberAsDouble();
  return std::isfinite(x) && x >= 0.0 ? float(x) : fallback;
}

Color colorOr(const std::vector<double>& v, Color fallback) {
  if (v.size() < 3) return fallback;
  Color out;
  for (int k = 0; k < 3; ++k) {
    const double x = v[size_t(k)];
    out[k] = std::isfinite(x) && x >= 0.0 ? float(std::min(x, 3.4e38)) : fallback[k];
  }
  return out;
}

// glTF's wrap mode value as ours; anything else is an error naming where.
Wrap wrapMode(const Context& c, int value, const std::string& path) {
  switch (value) {
    case int(Wrap::Repeat): return Wrap::Repeat;
    case int(Wrap::ClampToEdge): return Wrap::ClampToEdge;
    case int(Wrap::MirroredRepeat): return Wrap::MirroredRepeat;
    default: c.fail(path, "unknown wrap mode " + std::to_string(value));
  }
}

double numberOr(const tinygltf::Value& object, const char* key, double fallback, const Context& c, const std::string& path) {
  if (!object.IsObject() || !object.Has(key)) return fallback;
  const tinygltf::Value& v = object.Get(key);
  if (!v.IsNumber()) c.fail(path + "." + key, "must be a number");
  const double x = v.GetNumberAsDouble();
  if (!std::isfinite(x)) c.fail(path + "." + key, "non-finite value");
  return x;
}

glm::dvec2 pairOr(const tinygltf::Value& object, const char* key, glm::dvec2 fallback, const Context& c,
                  const std::string& path) {
  if (!object.IsObject() || !object.Has(key)) return fallback;
  const tinygltf::Value& v = object.Get(key);
  if (!v.IsArray() || v.ArrayLen() != 2 || !v.Get(0).IsNumber() || !v.Get(1).IsNumber())
    c.fail(path + "." + key, "must be an array of 2 numbers");
  const glm::dvec2 out(v.Get(0).GetNumberAsDouble(), v.Get(1).GetNumberAsDouble());
  if (!std::isfinite(out.x) || !std::isfinite(out.y)) c.fail(path + "." + key, "non-finite value");
  return out;
}

// A material's textureInfo as a TextureRef whose `image` is the glTF image index (remapped to
// Scene::images once the images are decoded); an invalid ref when the info names no texture or
// the texture no image we can read.
TextureRef textureRef(const Context& c, const tinygltf::TextureInfo& info, const std::string& path) {
  TextureRef ref;
  if (info.index < 0) return ref;
  const auto& m = c.model;
  if (size_t(info.index) >= m.textures.size())
    c.fail(path + ".index", "texture " + std::to_string(info.index) + " does not exist (" +
                                std::to_string(m.textures.size()) + " textures)");
  const tinygltf::Texture& t = m.textures[size_t(info.index)];
  const std::string tp = idx("textures", size_t(info.index));
  if (t.source < 0) {
    c.warn(tp + ": no source image we can read (only PNG and JPEG through `source`); untextured");
    return ref;
  }
  if (size_t(t.source) >= m.images.size())
    c.fail(tp + ".source", "image " + std::to_string(t.source) + " does not exist (" + std::to_string(m.images.size()) +
                               " images)");
  if (t.sampler >= 0) {
    if (size_t(t.sampler) >= m.samplers.size())
      c.fail(tp + ".sampler", "sampler " + std::to_string(t.sampler) + " does not exist");
    const tinygltf::Sampler& sm = m.samplers[size_t(t.sampler)];
    ref.wrapS = wrapMode(c, sm.wrapS, idx("samplers", size_t(t.sampler)) + ".wrapS");
    ref.wrapT = wrapMode(c, sm.wrapT, idx("samplers", size_t(t.sampler)) + ".wrapT");
  }
  if (info.texCoord < 0 || info.texCoord > 1) c.fail(path + ".texCoord", "only TEXCOORD_0 and _1 are supported");
  ref.texCoord = uint8_t(info.texCoord);
  if (const auto e = info.extensions.find("KHR_texture_transform"); e != info.extensions.end()) {
    const std::string ep = path + ".extensions.KHR_texture_transform";
    const glm::dvec2 offset = pairOr(e->second, "offset", {0.0, 0.0}, c, ep);
    const glm::dvec2 scale = pairOr(e->second, "scale", {1.0, 1.0}, c, ep);
    const double rotation = numberOr(e->second, "rotation", 0.0, c, ep);
    const double tc = numberOr(e->second, "texCoord", double(ref.texCoord), c, ep);
    if (tc != 0.0 && tc != 1.0) c.fail(ep + ".texCoord", "only TEXCOORD_0 and _1 are supported");
    ref.texCoord = uint8_t(tc);
    // uv' = T · R · S · (u, v, 1). R's columns are (cos, −sin) and (sin, cos): the rotation is
    // counter-clockwise as seen in the image, whose v axis points down. (The spec's GLSL reads
    // the other way as printed; the TextureTransformTest sample shows its green marker this way.)
    const double cr = std::cos(rotation), sr = std::sin(rotation);
    glm::dmat3 tr(1.0), rot(1.0), sc(1.0);
    tr[2] = glm::dvec3(offset, 1.0);
    rot[0] = glm::dvec3(cr, -sr, 0.0);
    rot[1] = glm::dvec3(sr, cr, 0.0);
    sc[0][0] = scale.x;
    sc[1][1] = scale.y;
    ref.uvTransform = glm::mat3(tr * rot * sc);
  }
  ref.image = t.source;
  return ref;
}

Material convertMaterial(const Context& c, const tinygltf::Material& gm, size_t index) {
  const auto& pbr = gm.pbrMetallicRoughness;
  const Color base = colorOr(pbr.baseColorFactor, Color(1.0f));
  const float alpha = pbr.baseColorFactor.size() == 4 && std::isfinite(pbr.baseColorFactor[3])
                          ? std::clamp(float(pbr.baseColorFactor[3]), 0.0f, 1.0f)
                          : 1.0f;
  // An unloaded metallicRoughnessTexture would scale metallicFactor (usually left at its default
  // 1): without it, read the surface as a dielectric rather than a polished metal.
  const bool metalTexture = pbr.metallicRoughnessTexture.index >= 0;
  const float metal = metalTexture ? 0.0f
                      : std::isfinite(pbr.metallicFactor) ? std::clamp(float(pbr.metallicFactor), 0.0f, 1.0f)
                                                          : 1.0f;
  const double rough = std::isfinite(pbr.roughnessFactor) ? std::clamp(pbr.roughnessFactor, 0.0, 1.0) : 1.0;
  auto ext = [&](const char* name) -> const tinygltf::Value* {
    const auto it = gm.extensions.find(name);
    return it == gm.extensions.end() ? nullptr : &it->second;
  };
  float transmission = 0.0f;
  if (const auto* t = ext("KHR_materials_transmission"))
    transmission = std::clamp(positiveOr(*t, "transmissionFactor", 0.0f), 0.0f, 1.0f);

  Material m;
  m.diffuse = base * (1.0f - metal) * (1.0f - transmission);
  m.specular = 0.04f * (1.0f - metal) + metal * base;
  m.reflect = metal * base;
  m.shininess = float(std::clamp(2.0 / std::max(rough * rough * rough * rough, 1e-4) - 2.0, 1.0, 1e4));
  float strength = 1.0f;
  if (const auto* e = ext("KHR_materials_emissive_strength")) strength = positiveOr(*e, "emissiveStrength", 1.0f);
  m.emission = colorOr(gm.emissiveFactor, Color(0.0f)) * strength;
  m.transmit = Color(transmission);
  m.ior = 1.5f;
  if (const auto* i = ext("KHR_materials_ior")) {
    const float ior = positiveOr(*i, "ior", 1.5f);
    m.ior = ior >= 1.0f ? ior : 1.5f;  // 0 (= no refraction in the extension) and below 1 unsupported
  }
  const std::string mp = idx("materials", index);
  m.diffuseTexture = textureRef(c, pbr.baseColorTexture, mp + ".pbrMetallicRoughness.baseColorTexture");
  m.emissionTexture = textureRef(c, gm.emissiveTexture, mp + ".emissiveTexture");
  if (ext("KHR_materials_unlit")) {
    m.emission = base;
    m.emissionTexture = m.diffuseTexture;
    m.unlit = true;
    m.diffuse = m.specular = m.reflect = m.transmit = Color(0.0f);
  }
  m.alpha = alpha;
  if (gm.alphaMode == "BLEND") {
    m.alphaMode = AlphaMode::Blend;  // applied per hit: see surface_material.h
    m.ior = 1.0f;
  } else if (gm.alphaMode == "MASK") {
    m.alphaMode = AlphaMode::Mask;
    const double cutoff = gm.alphaCutoff;
    if (!std::isfinite(cutoff) || cutoff < 0.0) c.fail(mp + ".alphaCutoff", "must be a non-negative number");
    m.alphaCutoff = float(cutoff);
  } else if (gm.alphaMode != "OPAQUE" && !gm.alphaMode.empty()) {
    c.fail(mp + ".alphaMode", "unknown mode \"" + gm.alphaMode + "\"");
  }
  return m;
}

Material defaultGltfMaterial() {
  Material m;  // baseColor 1, metallic 1, roughness 1 through the rule above
  m.diffuse = Color(0.0f);
  m.specular = Color(1.0f);
  m.reflect = Color(1.0f);
  m.shininess = 1.0f;
  return m;
}

bool finiteMatrix(const glm::dmat4& m) {
  for (int col = 0; col < 4; ++col)
    for (int row = 0; row < 4; ++row)
      if (!std::isfinite(m[col][row])) return false;
  return true;
}

// One primitive's geometry placed by `transform` (the identity for an instanced mesh, kept in
// object space): positions, normals (a mirroring transform reverses the winding, so the
// winding-based normal stays on the side the file's normals face), colours, texture coordinates.
// `last`: no later placement reads g, so its triangles and attributes are moved, not copied.
TriangleMesh buildMesh(const Context& c, Geometry& g, bool last, const AffineTransform& transform,
                       const std::string& path, const std::string& meshName, uint32_t material) {
  TriangleMesh mesh;
  mesh.name = meshName;
  mesh.material = material;
  mesh.positions.reserve(g.positions.size());
  for (const glm::dvec3& v : g.positions) mesh.positions.push_back(glm::vec3(transform.pointToWorld(v)));
  mesh.triangles = last ? std::move(g.triangles) : g.triangles;
  if (transform.determinant() < 0.0)
    for (glm::uvec3& t : mesh.triangles) std::swap(t.y, t.z);
  if (!g.normals.empty()) {
    bool bad = g.badNormals;
    mesh.normals.reserve(g.normals.size());
    for (const glm::dvec3& n : g.normals) {
      if (bad) break;
      const glm::dvec3 w = transform.normalToWorld(n);
      const double length = glm::length(w);
      if (!(length > 0.0) || !std::isfinite(length)) {
        bad = true;
        break;
      }
      mesh.normals.push_back(glm::vec3(w / length));
    }
    if (bad) {
      mesh.normals.clear();
      c.warn(path + ".attributes.NORMAL: non-finite or zero normals; geometric normals used");
    }
  }
  mesh.colors = last ? std::move(g.colors) : g.colors;
  mesh.texcoords[0] = last ? std::move(g.texcoords[0]) : g.texcoords[0];
  mesh.texcoords[1] = last ? std::move(g.texcoords[1]) : g.texcoords[1];
  return mesh;
}

// EXT_mesh_gpu_instancing: one world matrix per instance, the node's world × T·R·S of each.
std::vector<glm::dmat4> gpuInstances(const Context& c, const tinygltf::Value& ext, const std::string& path,
                                     const glm::dmat4& nodeWorld) {
  if (!ext.IsObject() || !ext.Has("attributes") || !ext.Get("attributes").IsObject())
    c.fail(path, "no attributes object");
  const tinygltf::Value& attributes = ext.Get("attributes");
  std::optional<size_t> count;
  auto read = [&](const char* key, int type, const std::vector<int>& allowed) {
    std::vector<double> v;
    if (!attributes.Has(key)) return v;
    const tinygltf::Value& a = attributes.Get(key);
    const std::string ap = path + ".attributes." + key;
    if (!a.IsInt()) c.fail(ap, "must be an accessor index");
    v = readAccessor(c, a.GetNumberAsInt(), ap, {type}, allowed);
    const size_t n = v.size() / size_t(type == TINYGLTF_TYPE_VEC4 ? 4 : 3);
    if (count && *count != n) c.fail(ap, "count differs from the other attributes' (" + std::to_string(*count) + ")");
    count = n;
    if (!finite(v)) c.fail(ap, "non-finite value");
    return v;
  };
  const std::vector<double> t = read("TRANSLATION", TINYGLTF_TYPE_VEC3, {TINYGLTF_COMPONENT_TYPE_FLOAT});
  const std::vector<double> r =
      read("ROTATION", TINYGLTF_TYPE_VEC4,
           {TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_COMPONENT_TYPE_BYTE, TINYGLTF_COMPONENT_TYPE_SHORT});
  const std::vector<double> s = read("SCALE", TINYGLTF_TYPE_VEC3, {TINYGLTF_COMPONENT_TYPE_FLOAT});
  if (!count) c.fail(path + ".attributes", "none of TRANSLATION, ROTATION, SCALE");
  if (*count > kMaxPlacements) c.fail(path, "more than 2^20 instances");
  std::vector<glm::dmat4> worlds;
  worlds.reserve(*count);
  for (size_t i = 0; i < *count; ++i) {
    glm::dmat4 tm(1.0), rm(1.0), sm(1.0);
    if (!t.empty()) tm[3] = glm::dvec4(t[3 * i], t[3 * i + 1], t[3 * i + 2], 1.0);
    if (!r.empty()) {
      glm::dquat q(r[4 * i + 3], r[4 * i], r[4 * i + 1], r[4 * i + 2]);
      const double length = glm::length(q);
      if (!(length > 0.0)) c.fail(path + ".attributes.ROTATION", "zero quaternion at " + std::to_string(i));
      rm = glm::dmat4(glm::mat3_cast(q / length));
    }
    if (!s.empty()) {
      sm[0][0] = s[3 * i];
      sm[1][1] = s[3 * i + 1];
      sm[2][2] = s[3 * i + 2];
    }
    worlds.push_back(nodeWorld * tm * rm * sm);
  }
  return worlds;
}

struct Placement {
  size_t node;
  glm::dmat4 world;
};

// The box around the vertices the triangles use (each visited once; a file may carry others),
// counting only those validation keeps: finite and within ±kMaxCoordinate. Empty (lo > hi) when
// none is left. Indices must be in range. Min and max are exact in any precision.
template <class Positions>  // std::vector<glm::dvec3> (decoded) or a mesh's PaddedVec3Array
std::pair<glm::dvec3, glm::dvec3> usedBounds(const Positions& positions, const std::vector<glm::uvec3>& triangles) {
  std::vector<uint8_t> used(positions.size(), 0);
  for (const glm::uvec3& t : triangles) used[t.x] = used[t.y] = used[t.z] = 1;
  glm::dvec3 lo(std::numeric_limits<double>::infinity()), hi(-std::numeric_limits<double>::infinity());
  for (size_t v = 0; v < positions.size(); ++v) {
    const glm::dvec3 q(positions[v]);
    if (!used[v] || !(std::abs(q.x) <= kMaxCoordinate && std::abs(q.y) <= kMaxCoordinate &&
                      std::abs(q.z) <= kMaxCoordinate))
      continue;
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], q[k]);
      hi[k] = std::max(hi[k], q[k]);
    }
  }
  return {lo, hi};
}

// tinygltf's file access for external buffers and images: only regular files in the model's
// folder (unless allowed), read by readModelFile; ~ and $VARIABLES are not expanded, and the
// current directory is not searched. The first refusal is kept for the error message.
struct FileGate {
  std::string folder;  // absolute; tinygltf joins it with each URI
  bool allowOutside = false;
  std::string failure;

  // The URI as the file wrote it (after tinygltf's percent-decoding), for messages.
  std::string uri(const std::string& path) const {
    return path.rfind(folder + "/", 0) == 0 ? path.substr(folder.size() + 1) : path;
  }
  tinygltf::FsCallbacks callbacks() {
    tinygltf::FsCallbacks fs{};
    // Only the folder-relative candidate "exists", so tinygltf reads it and never tries "./uri".
    fs.FileExists = [](const std::string& path, void* user) {
      const auto& gate = *static_cast<const FileGate*>(user);
      return path.rfind(gate.folder + "/", 0) == 0;
    };
    fs.ExpandFilePath = [](const std::string& path, void*) { return path; };
    fs.ReadWholeFile = [](std::vector<unsigned char>* out, std::string* err, const std::string& path, void* user) {
      auto& gate = *static_cast<FileGate*>(user);
      std::string reason;
      if (!gate.allowOutside && !liesInside(path, gate.folder))
        reason = "outside the model's folder " + gate.folder + " (rt render --allow-outside-paths permits it)";
      else if (!readModelFile(path, *out, reason))
        reason = "cannot read " + path + ": " + reason;
      else if (out->empty())
        reason = "empty file " + path;
      if (reason.empty()) return true;
      const std::string message = "uri \"" + gate.uri(path) + "\": " + reason;
      if (gate.failure.empty()) gate.failure = message;
      if (err) *err += message + "\n";
      return false;
    };
    fs.WriteWholeFile = nullptr;
    fs.user_data = this;
    return fs;
  }
};

uint32_t readU32(const std::vector<unsigned char>& b, size_t at) {
  return uint32_t(b[at]) | uint32_t(b[at + 1]) << 8 | uint32_t(b[at + 2]) << 16 | uint32_t(b[at + 3]) << 24;
}

// Checks a GLB's header and chunk table against the bytes present before tinygltf reads it
// (tinygltf 2.7 bounds the BIN chunk without its 8-byte header, and its messages name no
// place). Returns the length the header declares, which the chunks fill.
uint32_t checkGlb(const std::vector<unsigned char>& b, const std::string& name) {
  auto fail = [&](const std::string& reason) { throw InputError(name + ": GLB " + reason); };
  if (b.size() < 12) fail("truncated: " + std::to_string(b.size()) + " bytes, the header needs 12");
  if (std::memcmp(b.data(), "glTF", 4) != 0) fail("header: no glTF magic");
  if (readU32(b, 4) != 2) fail("header: version " + std::to_string(readU32(b, 4)) + ", only 2 is supported");
  const uint32_t length = readU32(b, 8);
  if (length > b.size())
    fail("truncated: the header declares " + std::to_string(length) + " bytes, the file has " + std::to_string(b.size()));
  size_t at = 12;
  for (int chunk = 0; at < length; ++chunk) {
    const std::string where = "chunk " + std::to_string(chunk) + " at byte " + std::to_string(at);
    if (length - at < 8) fail(where + ": truncated chunk header");
    const uint64_t chunkLength = readU32(b, at);
    const uint32_t type = readU32(b, at + 4);
    if (chunkLength > length - at - 8)
      fail(where + ": length " + std::to_string(chunkLength) + " runs past the end of the file (" +
           std::to_string(length) + " bytes)");
    if (chunk == 0 && type != 0x4E4F534Au) fail(where + ": the first chunk must be JSON");
    if (chunk == 0 && chunkLength == 0) fail(where + ": empty JSON chunk");
    if (chunk == 1 && type != 0x004E4942u) fail(where + ": the second chunk must be BIN");
    if (chunk == 1 && chunkLength % 4 != 0) fail(where + ": BIN length " + std::to_string(chunkLength) + " is not a multiple of 4");
    at += 8 + size_t(chunkLength);
  }
  if (at == 12) fail("no JSON chunk");
  return length;
}

// tinygltf parses extras and extensions recursively, a few stack frames per level: 100,000
// nested '[' overflowed the stack. The JSON (a .glb's first chunk, whose bounds checkGlb has
// verified) is checked before it parses.
void checkNesting(const std::vector<unsigned char>& bytes, bool binary, const std::string& name) {
  constexpr int kMaxNesting = 512;
  size_t offset = 0, length = bytes.size();
  if (binary) {
    if (bytes.size() < 20) return;
    offset = 20;
    length = std::min<size_t>(readU32(bytes, 12), bytes.size() - offset);
  }
  checkJsonNesting(std::string_view(reinterpret_cast<const char*>(bytes.data()) + offset, length), kMaxNesting, name);
}

}  // namespace

bool isGltfPath(const fs::path& file) {
  std::string ext = file.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char ch) { return char(std::tolower(ch)); });
  return ext == ".gltf" || ext == ".glb";
}

namespace {

Scene loadGltfFile(const fs::path& file, std::vector<std::string>& warnings, const GltfLoadOptions& options) {
  const std::optional<int>& sceneIndex = options.scene;
  const std::optional<std::string>& cameraChoice = options.camera;
  const FileAccess& access = options.files;
  const std::optional<glm::dmat4>& root = options.root;
  const std::string name = file.string();
  std::vector<unsigned char> bytes;
  if (std::string error; !readModelFile(file, bytes, error)) throw InputError(name + ": cannot open: " + error);

  tinygltf::Model model;
  tinygltf::TinyGLTF reader;
  // tinygltf hands every image's encoded bytes (data URI, external file or GLB buffer view) to
  // this callback: keep them; only the images the placed materials use are decoded, below.
  std::map<int, std::vector<unsigned char>> encoded;
  reader.SetImageLoader(
      [](tinygltf::Image* image, const int index, std::string*, std::string*, int, int, const unsigned char* bytes,
         int size, void* user) {
        // An image in a bufferView arrives as a pointer tinygltf never checked against its
        // buffer: those bytes are not touched here but read later through checkedRange.
        if (image && image->bufferView >= 0) return true;
        if (bytes && size > 0) (*static_cast<std::map<int, std::vector<unsigned char>>*>(user))[index].assign(bytes, bytes + size);
        return true;
      },
      &encoded);
  std::error_code ec;
  FileGate gate{fs::absolute(file, ec).parent_path().string(), access.allowOutsidePaths, {}};
  reader.SetFsCallbacks(gate.callbacks());
  std::string err, warn;
  std::string ext = file.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char ch) { return char(std::tolower(ch)); });
  bool ok = false;
  if (bytes.empty()) throw InputError(name + ": empty file");
  if (ext == ".glb") {
    const uint32_t length = checkGlb(bytes, name);
    checkNesting(bytes, true, name);
    ok = reader.LoadBinaryFromMemory(&model, &err, &warn, bytes.data(), length, gate.folder);
  } else {
    checkNesting(bytes, false, name);
    ok = reader.LoadASCIIFromString(&model, &err, &warn, reinterpret_cast<const char*>(bytes.data()),
                                    unsigned(bytes.size()), gate.folder);
  }
  if (!gate.failure.empty()) throw InputError(name + ": " + gate.failure);  // tinygltf only warns for images
  if (!ok) {
    std::string first = err.substr(0, err.find('\n'));
    if (first.empty()) first = "cannot parse";
    throw InputError(name + ": " + first);
  }
  const Context c{model, name, warnings};
  if (!warn.empty()) c.warn("tinygltf: " + warn.substr(0, warn.find('\n')));

  for (size_t i = 0; i < model.extensionsRequired.size(); ++i)
    if (!kSupported.count(model.extensionsRequired[i]))
      c.fail(idx("extensionsRequired", i), "required extension " + model.extensionsRequired[i] + " is not supported");
  for (const std::string& e : model.extensionsUsed)
    if (!kSupported.count(e)) c.warn("extension " + e + " is not supported; ignored");
  {
    size_t ignored = 0;
    for (const auto& gm : model.materials)
      ignored += (gm.normalTexture.index >= 0) + (gm.occlusionTexture.index >= 0) +
                 (gm.pbrMetallicRoughness.metallicRoughnessTexture.index >= 0);
    if (ignored > 0)
      c.warn(std::to_string(ignored) + " normal, occlusion or metallic-roughness texture" + (ignored == 1 ? "" : "s") +
             " ignored (base colour and emissive textures are used)");
  }

  Scene scene;
  scene.name = file.stem().string();
  scene.materials.push_back(defaultGltfMaterial());
  scene.materialNames.push_back("glTF default");
  for (size_t i = 0; i < model.materials.size(); ++i) {
    scene.materials.push_back(convertMaterial(c, model.materials[i], i));
    scene.materialNames.push_back(model.materials[i].name.empty() ? idx("materials", i) : model.materials[i].name);
  }

  // The whole node graph, reached or not, must be a forest: every child index exists, no node has
  // two parents, and following parents from any node ends at a root.
  std::vector<size_t> rootParent;  // each node's parent (SIZE_MAX for none), kept for the scenes' roots
  {
    std::vector<size_t> parentOf(model.nodes.size(), SIZE_MAX), slotOf(model.nodes.size(), 0);
    for (size_t n = 0; n < model.nodes.size(); ++n) {
      const auto& children = model.nodes[n].children;
      for (size_t k = 0; k < children.size(); ++k) {
        const int ch = children[k];
        if (ch < 0 || size_t(ch) >= model.nodes.size())
          c.fail(idx("nodes", n) + "." + idx("children", k), "node " + std::to_string(ch) + " does not exist");
        if (parentOf[size_t(ch)] != SIZE_MAX)
          c.fail(idx("nodes", size_t(ch)),
                 "has two parents (" + idx("nodes", parentOf[size_t(ch)]) + "." + idx("children", slotOf[size_t(ch)]) +
                     " and " + idx("nodes", n) + "." + idx("children", k) +
                     "); glTF nodes form a tree, a mesh is shared by naming it from several nodes");
        parentOf[size_t(ch)] = n;
        slotOf[size_t(ch)] = k;
      }
    }
    // With one parent each, a walk up from any node either reaches a root or loops; nodes already
    // known to reach a root end later walks early, so this is linear.
    std::vector<uint8_t> state(model.nodes.size(), 0);  // 0 unvisited, 1 on the current walk, 2 reaches a root
    for (size_t n = 0; n < model.nodes.size(); ++n) {
      size_t m = n;
      while (m != SIZE_MAX && state[m] == 0) {
        state[m] = 1;
        m = parentOf[m];
      }
      if (m != SIZE_MAX && state[m] == 1) c.fail(idx("nodes", m), "the node hierarchy has a cycle through this node");
      for (m = n; m != SIZE_MAX && state[m] == 1; m = parentOf[m]) state[m] = 2;
    }
    rootParent = std::move(parentOf);
  }

  // A scene's root must be a root: a node some other node lists as its child is not one.
  for (size_t si = 0; si < model.scenes.size(); ++si)
    for (size_t r = 0; r < model.scenes[si].nodes.size(); ++r) {
      const int root = model.scenes[si].nodes[r];
      const std::string at = idx("scenes", si) + "." + idx("nodes", r);
      if (root < 0 || size_t(root) >= model.nodes.size()) c.fail(at, "node " + std::to_string(root) + " does not exist");
      if (rootParent[size_t(root)] != SIZE_MAX)
        c.fail(at, "node " + std::to_string(root) + " is not a root: " + idx("nodes", rootParent[size_t(root)]) +
                       " lists it as a child");
    }

  // The root nodes.
  std::vector<int> roots;
  if (sceneIndex) {
    if (*sceneIndex < 0 || size_t(*sceneIndex) >= model.scenes.size())
      throw InputError(name + ": scene " + std::to_string(*sceneIndex) + " does not exist (" +
                       std::to_string(model.scenes.size()) + " scenes)");
    roots = model.scenes[size_t(*sceneIndex)].nodes;
  } else if (model.defaultScene >= 0) {
    if (size_t(model.defaultScene) >= model.scenes.size())
      c.fail("scene", std::to_string(model.defaultScene) + " does not exist");
    roots = model.scenes[size_t(model.defaultScene)].nodes;
  } else if (!model.scenes.empty()) {
    roots = model.scenes[0].nodes;
  } else {  // no scene: every node nobody parents
    std::vector<bool> child(model.nodes.size(), false);
    for (const auto& n : model.nodes)
      for (int k : n.children)
        if (k >= 0 && size_t(k) < child.size()) child[size_t(k)] = true;
    for (size_t i = 0; i < model.nodes.size(); ++i)
      if (!child[i]) roots.push_back(int(i));
  }

  // Depth-first, in document order. The spec makes the hierarchy a forest: a cycle, or a node
  // reached twice (two parents, or a root that is also a child), is an error.
  std::vector<Placement> placements;
  {
    struct Frame {
      size_t node;
      glm::dmat4 world;
      size_t nextChild;
    };
    std::vector<Frame> stack;
    std::vector<bool> onStack(model.nodes.size(), false);
    std::vector<std::string> reachedFrom(model.nodes.size());  // the first parent or root list, once placed
    for (size_t r = 0; r < roots.size(); ++r) {
      const int root = roots[r];
      if (root < 0 || size_t(root) >= model.nodes.size())
        c.fail("scenes.nodes[" + std::to_string(r) + "]", "node " + std::to_string(root) + " does not exist");
      auto enter = [&](size_t n, const glm::dmat4& parent, const std::string& from) {
        if (onStack[n]) c.fail(idx("nodes", n), "the node hierarchy has a cycle through this node");
        if (!reachedFrom[n].empty())
          c.fail(idx("nodes", n), "has two parents (" + reachedFrom[n] + " and " + from +
                                      "); glTF nodes form a tree, a mesh is shared by naming it from several nodes");
        reachedFrom[n] = from;
        if (placements.size() >= kMaxPlacements) c.fail(idx("nodes", n), "more than 2^20 node placements");
        const glm::dmat4 world = parent * localMatrix(c, n);
        if (!std::isfinite(glm::determinant(world))) c.fail(idx("nodes", n), "non-finite world transform");
        onStack[n] = true;
        placements.push_back({n, world});
        stack.push_back({n, world, 0});
      };
      enter(size_t(root), glm::dmat4(1.0), "scenes.nodes[" + std::to_string(r) + "]");
      while (!stack.empty()) {
        Frame& f = stack.back();
        const tinygltf::Node& node = model.nodes[f.node];
        if (f.nextChild == node.children.size()) {
          onStack[f.node] = false;
          stack.pop_back();
          continue;
        }
        const size_t k = f.nextChild++;
        const int ch = node.children[k];
        if (ch < 0 || size_t(ch) >= model.nodes.size())
          c.fail(idx("nodes", f.node) + "." + idx("children", k), "node " + std::to_string(ch) + " does not exist");
        const glm::dmat4 parent = f.world;  // enter may reallocate the stack
        enter(size_t(ch), parent, idx("nodes", f.node) + "." + idx("children", k));
      }
    }
  }

  // A JSON scene's placement of this file (its transform, its re-centring included), in double.
  if (root)
    for (Placement& p : placements) p.world = *root * p.world;

  // Camera: the chosen one, else the first placed, else a default framing.
  std::optional<size_t> chosen;
  if (cameraChoice) {
    for (size_t i = 0; i < model.cameras.size() && !chosen; ++i)
      if (model.cameras[i].name == *cameraChoice) chosen = i;
    if (!chosen) {
      size_t used = 0;
      const bool numeric = !cameraChoice->empty() &&
                           std::all_of(cameraChoice->begin(), cameraChoice->end(), [](char ch) { return ch >= '0' && ch <= '9'; });
      if (numeric && cameraChoice->size() < 10) used = std::stoul(*cameraChoice);
      if (!numeric || used >= model.cameras.size())
        throw InputError(name + ": no camera named or numbered \"" + *cameraChoice + "\" (" +
                         std::to_string(model.cameras.size()) + " cameras)");
      chosen = used;
    }
  }
  const Placement* cameraNode = nullptr;
  for (const Placement& p : placements) {
    const int ci = model.nodes[p.node].camera;
    if (ci < 0) continue;
    if (size_t(ci) >= model.cameras.size())
      c.fail(idx("nodes", p.node) + ".camera", "camera " + std::to_string(ci) + " does not exist");
    if (!chosen || size_t(ci) == *chosen) {
      cameraNode = &p;
      break;
    }
  }
  if (chosen && !cameraNode)
    throw InputError(name + ": " + idx("cameras", *chosen) + ": no node of the scene places this camera");


  // Geometry. A mesh placed once is baked into world space; a mesh placed by several nodes, or by
  // EXT_mesh_gpu_instancing, is built once in object space and placed as instances.
  struct MeshUse {
    size_t placement;
    std::vector<glm::dmat4> worlds;  // one per instance: the node's world, or × each GPU instance's TRS
  };
  std::vector<MeshUse> uses;
  std::vector<size_t> useCount(model.meshes.size(), 0);
  size_t totalInstances = 0;
  for (size_t pi = 0; pi < placements.size(); ++pi) {
    const Placement& p = placements[pi];
    const tinygltf::Node& node = model.nodes[p.node];
    if (node.mesh < 0) continue;
    if (size_t(node.mesh) >= model.meshes.size())
      c.fail(idx("nodes", p.node) + ".mesh", "mesh " + std::to_string(node.mesh) + " does not exist");
    MeshUse use{pi, {}};
    const auto gi = node.extensions.find("EXT_mesh_gpu_instancing");
    if (gi != node.extensions.end()) {
      use.worlds = gpuInstances(c, gi->second, idx("nodes", p.node) + ".extensions.EXT_mesh_gpu_instancing", p.world);
      useCount[size_t(node.mesh)] += 2;  // instanced however few
    } else {
      use.worlds.push_back(p.world);
      useCount[size_t(node.mesh)] += 1;
    }
    // Every world places each of the mesh's primitives: that product is what gets built.
    totalInstances += use.worlds.size() * std::max<size_t>(1, model.meshes[size_t(node.mesh)].primitives.size());
    if (totalInstances > kMaxPlacements)
      c.fail(idx("nodes", p.node), "more than 2^20 mesh-primitive placements");
    uses.push_back(std::move(use));
  }

  std::map<std::pair<size_t, size_t>, Geometry> cache;  // decoded once per (mesh, primitive)
  auto isTriangles = [](const tinygltf::Primitive& prim) {
    const int mode = prim.mode < 0 ? TINYGLTF_MODE_TRIANGLES : prim.mode;
    return mode == TINYGLTF_MODE_TRIANGLES || mode == TINYGLTF_MODE_TRIANGLE_STRIP || mode == TINYGLTF_MODE_TRIANGLE_FAN;
  };

  // Re-centring, as for JSON scenes (unless a JSON scene places this file): where the camera lies
  // farther than kRecentreBeyond from the origin in any coordinate, every placement is moved in
  // double so that the camera's position becomes the origin, before anything is rounded to
  // float; Scene::origin keeps the offset. Without a placed camera the default framing looks at
  // the centre of the placed geometry's bounds, which stands in for it: the decoded positions'
  // box, its corners through each placement's world.
  if (!root) {
    std::optional<glm::dvec3> viewpoint;
    if (cameraNode) {
      viewpoint = glm::dvec3(cameraNode->world[3]);
    } else {
      glm::dvec3 lo(std::numeric_limits<double>::infinity()), hi(-std::numeric_limits<double>::infinity());
      for (const MeshUse& use : uses) {
        const auto meshIndex = size_t(model.nodes[placements[use.placement].node].mesh);
        for (size_t pi = 0; pi < model.meshes[meshIndex].primitives.size(); ++pi) {
          if (!isTriangles(model.meshes[meshIndex].primitives[pi])) continue;
          auto it = cache.find({meshIndex, pi});
          if (it == cache.end()) it = cache.emplace(std::make_pair(meshIndex, pi), readGeometry(c, meshIndex, pi)).first;
          // A stray vertex must not move the scene: only what the triangles use and validation keeps.
          const auto [olo, ohi] = usedBounds(it->second.positions, it->second.triangles);
          if (!(olo.x <= ohi.x)) continue;
          for (const glm::dmat4& world : use.worlds)
            for (int corner = 0; corner < 8; ++corner) {
              const glm::dvec3 q(corner & 1 ? ohi.x : olo.x, corner & 2 ? ohi.y : olo.y, corner & 4 ? ohi.z : olo.z);
              const glm::dvec3 w(world * glm::dvec4(q, 1.0));
              lo = glm::min(lo, w);
              hi = glm::max(hi, w);
            }
        }
      }
      const glm::dvec3 center = 0.5 * lo + 0.5 * hi;  // halves first: no overflow near the range's end
      if (std::isfinite(center.x) && std::isfinite(center.y) && std::isfinite(center.z)) viewpoint = center;
    }
    if (viewpoint && glm::any(glm::greaterThan(glm::abs(*viewpoint), glm::dvec3(kRecentreBeyond)))) {
      scene.origin = *viewpoint;
      const glm::dmat4 shift = glm::translate(glm::dmat4(1.0), -scene.origin);
      for (Placement& p : placements) p.world = shift * p.world;
      for (MeshUse& use : uses)
        for (glm::dmat4& world : use.worlds) world = shift * world;
    }
  }

  uint32_t nextObjectId = 0;
  std::map<std::pair<size_t, size_t>, uint32_t> prototypes;  // (mesh, primitive) → instanced mesh index, or ~0u
  std::set<size_t> warnedModes, warnedSingular;
  for (const MeshUse& use : uses) {
    const Placement& p = placements[use.placement];
    const auto meshIndex = size_t(model.nodes[p.node].mesh);
    const tinygltf::Mesh& gmesh = model.meshes[meshIndex];
    const bool instanced = useCount[meshIndex] > 1;
    for (size_t pi = 0; pi < gmesh.primitives.size(); ++pi) {
      const tinygltf::Primitive& prim = gmesh.primitives[pi];
      const std::string path = idx("meshes", meshIndex) + "." + idx("primitives", pi);
      if (!isTriangles(prim)) {
        const int mode = prim.mode;
        if (mode < 0 || mode > TINYGLTF_MODE_TRIANGLE_FAN) c.fail(path + ".mode", "unknown mode " + std::to_string(mode));
        if (warnedModes.insert(meshIndex).second)
          c.warn(idx("meshes", meshIndex) + ": point and line primitives skipped");
        continue;
      }
      if (prim.material >= 0 && size_t(prim.material) >= model.materials.size())
        c.fail(path + ".material", "material " + std::to_string(prim.material) + " does not exist");
      auto it = cache.find({meshIndex, pi});
      if (it == cache.end()) it = cache.emplace(std::make_pair(meshIndex, pi), readGeometry(c, meshIndex, pi)).first;
      Geometry& g = it->second;
      const std::string meshName =
          name + ": " + (gmesh.name.empty() ? idx("meshes", meshIndex) : gmesh.name) + "." + idx("primitives", pi);
      const uint32_t material = prim.material < 0 ? 0u : uint32_t(prim.material) + 1;

      if (instanced) {
        auto proto = prototypes.find({meshIndex, pi});
        if (proto == prototypes.end()) {
          TriangleMesh mesh = buildMesh(c, g, /*last=*/false, AffineTransform(), path, meshName, material);
          mesh.instanced = true;
          removeInvalidTriangles(mesh, warnings);
          uint32_t index = ~0u;
          if (!mesh.triangles.empty()) {
            index = uint32_t(scene.meshes.size());
            scene.meshes.push_back(std::move(mesh));
          }
          proto = prototypes.emplace(std::make_pair(meshIndex, pi), index).first;
        }
        if (proto->second == ~0u) continue;
        for (const glm::dmat4& world : use.worlds) {
          const AffineTransform transform(world);
          const double det = transform.determinant();
          if (!(det != 0.0) || !std::isfinite(det) || !finiteMatrix(transform.objectFromWorld())) {
            if (warnedSingular.insert(p.node).second)
              c.warn(idx("nodes", p.node) + ": a singular instance transform; that placement skipped");
            continue;
          }
          scene.instances.push_back(MeshInstance{proto->second, transform, nextObjectId++});
        }
        continue;
      }

      // Baked: this is the mesh's only placement (useCount 1), so nothing reads g again.
      TriangleMesh mesh = buildMesh(c, g, /*last=*/true, AffineTransform(use.worlds[0]), path, meshName, material);
      mesh.objectId = nextObjectId++;
      removeInvalidTriangles(mesh, warnings);
      if (mesh.triangles.empty()) continue;
      scene.meshes.push_back(std::move(mesh));
    }
  }
  for (TriangleMesh& m : scene.meshes)
    if (m.instanced) m.objectId = ~0u;  // never hit as itself: an instance's id is reported
  for (const MeshInstance& inst : scene.instances)
    if (scene.meshes[inst.mesh].objectId == ~0u) scene.meshes[inst.mesh].objectId = inst.objectId;

  // Textures: every image a placed primitive's material uses, decoded once (all are sRGB colour
  // textures: base colour and emissive) before rendering starts; references remapped to
  // Scene::images. Unused images are never decoded, and scenes without textures never load
  // the decoder.
  {
    std::vector<bool> used(scene.materials.size(), false);
    for (const TriangleMesh& m : scene.meshes) used[m.material] = true;
    std::map<int, int32_t> decoded;  // glTF image → Scene::images
    for (size_t mi = 0; mi < scene.materials.size(); ++mi) {
      Material& m = scene.materials[mi];
      for (TextureRef* ref : {&m.diffuseTexture, &m.emissionTexture}) {
        if (!ref->valid()) continue;
        if (!used[mi]) {
          ref->image = -1;
          continue;
        }
        auto it = decoded.find(ref->image);
        if (it == decoded.end()) {
          const tinygltf::Image& gi = model.images[size_t(ref->image)];
          const std::string ip = idx("images", size_t(ref->image));
          std::span<const unsigned char> data;
          if (gi.bufferView >= 0) {
            const size_t view = size_t(gi.bufferView);
            const size_t length = view < model.bufferViews.size() ? model.bufferViews[view].byteLength : 0;
            const ByteRange r = checkedRange(c, ip, gi.bufferView, 0, length, 1, 1);
            data = {r.data, length};
          } else if (const auto bytes = encoded.find(ref->image); bytes != encoded.end()) {
            data = bytes->second;
          }
          if (data.empty()) c.fail(ip, "no image data");
          // glTF's two image formats, by their signatures: no other decoder sees a model's bytes.
          const bool png = data.size() >= 8 && std::memcmp(data.data(), "\x89PNG\r\n\x1a\n", 8) == 0;
          const bool jpeg = data.size() >= 3 && data[0] == 0xFF && data[1] == 0xD8 && data[2] == 0xFF;
          if (!png && !jpeg) c.fail(ip, "not a PNG or JPEG image (glTF's two image formats)");
          std::string error;
          const std::string hint = imageFormatHint(gi.mimeType, gi.uri);
          std::optional<TextureImage> image = decodeImage(data, hint, true, error);
          if (!image) c.fail(ip, "cannot decode" + (gi.uri.empty() || gi.uri.rfind("data:", 0) == 0 ? std::string() : " " + gi.uri) + ": " + error);
          it = decoded.emplace(ref->image, int32_t(scene.images.size())).first;
          scene.images.push_back(std::move(*image));
          encoded.erase(ref->image);
        }
        ref->image = it->second;
      }
    }
  }

  // Lights.
  for (const Placement& p : placements) {
    const tinygltf::Node& node = model.nodes[p.node];
    const auto e = node.extensions.find("KHR_lights_punctual");
    if (e == node.extensions.end() || !e->second.IsObject() || !e->second.Has("light")) continue;
    const tinygltf::Value& v = e->second.Get("light");
    const std::string lp = idx("nodes", p.node) + ".extensions.KHR_lights_punctual.light";
    if (!v.IsInt()) c.fail(lp, "must be an integer");
    const int li = v.GetNumberAsInt();
    if (li < 0 || size_t(li) >= model.lights.size()) c.fail(lp, "light " + std::to_string(li) + " does not exist");
    const tinygltf::Light& gl = model.lights[size_t(li)];
    const double intensity = std::isfinite(gl.intensity) && gl.intensity >= 0.0 ? gl.intensity : 1.0;
    const Color color = colorOr(gl.color, Color(1.0f)) * float(intensity) * kLightScale;
    if (gl.type == "directional") {
      const glm::dvec3 d = glm::dmat3(p.world) * glm::dvec3(0, 0, -1);
      const double length = glm::length(d);
      if (!(length > 0.0)) c.fail(idx("nodes", p.node), "degenerate transform for a directional light");
      scene.lights.push_back(DirectionalLight{glm::vec3(d / length), color});
    } else {
      const std::string lightPath = "KHR_lights_punctual.lights[" + std::to_string(li) + "]";
      if (gl.type != "point" && gl.type != "spot") c.fail(lightPath + ".type", "unknown type \"" + gl.type + "\"");
      PointLight light;
      light.position = glm::vec3(p.world[3]);
      light.intensity = color;
      light.attenuation = {0, 0, 1};  // the inverse square, not clamped near the light
      light.clampNear = false;
      if (!std::isfinite(gl.range) || gl.range < 0.0) c.fail(lightPath + ".range", "must be a positive number");
      light.range = float(gl.range);  // 0: tinygltf's "absent"
      if (gl.type == "point") {
        scene.lights.push_back(light);
      } else {
        const double inner = gl.spot.innerConeAngle, outer = gl.spot.outerConeAngle;
        if (!(inner >= 0.0 && inner < outer && outer <= std::numbers::pi / 2))
          c.fail(lightPath + ".spot", "cone angles must satisfy 0 <= innerConeAngle < outerConeAngle <= π/2");
        const glm::dvec3 d = glm::dmat3(p.world) * glm::dvec3(0, 0, -1);
        const double length = glm::length(d);
        if (!(length > 0.0)) c.fail(idx("nodes", p.node), "degenerate transform for a spot light");
        SpotLight spot;
        spot.point = light;
        spot.direction = glm::vec3(d / length);
        spot.cosInner = float(std::cos(inner));
        spot.cosOuter = float(std::cos(outer));
        scene.lights.push_back(spot);
      }
    }
  }

  // Camera: the chosen one (found above), else the first placed, else a default framing.
  // The default framing's box: only without a placed camera.
  glm::dvec3 lo(std::numeric_limits<double>::infinity()), hi(-std::numeric_limits<double>::infinity());
  if (!cameraNode) {
    std::vector<std::pair<glm::dvec3, glm::dvec3>> meshBounds;
    for (const TriangleMesh& m : scene.meshes) {
      meshBounds.push_back(usedBounds(m.positions, m.triangles));
      if (!m.instanced) {
        lo = glm::min(lo, meshBounds.back().first);
        hi = glm::max(hi, meshBounds.back().second);
      }
    }
    for (const MeshInstance& inst : scene.instances)  // the corners of each instanced box
      for (int corner = 0; corner < 8; ++corner) {
        const auto& [mlo, mhi] = meshBounds[inst.mesh];
        const glm::dvec3 q(corner & 1 ? mhi.x : mlo.x, corner & 2 ? mhi.y : mlo.y, corner & 4 ? mhi.z : mlo.z);
        const glm::dvec3 w = inst.transform.pointToWorld(q);
        lo = glm::min(lo, w);
        hi = glm::max(hi, w);
      }
  }
  const bool haveBounds = lo.x <= hi.x;
  const glm::dvec3 center = haveBounds ? (lo + hi) * 0.5 : glm::dvec3(0.0);
  const double radius = haveBounds ? std::max(glm::length(hi - lo) * 0.5, 1e-6) : 1.0;
  auto frame = [&](double fovDegrees) {
    const double half = fovDegrees * std::numbers::pi / 360.0;
    const double distance = radius / std::sin(half);
    // From the front (+z), raised by atan(1/4) ≈ 14° so that a ground plane is not seen edge-on.
    scene.camera.from = glm::vec3(center + distance * glm::normalize(glm::dvec3(0, 0.25, 1)));
    scene.camera.to = glm::vec3(center);
    scene.camera.up = {0, 1, 0};
    scene.camera.fovY = float(fovDegrees);
  };

  scene.image.width = 640;
  scene.image.height = 480;
  if (cameraNode) {
    const tinygltf::Camera& gc = model.cameras[size_t(model.nodes[cameraNode->node].camera)];
    const std::string cp = idx("cameras", size_t(model.nodes[cameraNode->node].camera));
    const glm::dmat4& w = cameraNode->world;
    const glm::dvec3 eye(w[3]);
    glm::dvec3 forward = glm::dmat3(w) * glm::dvec3(0, 0, -1);
    glm::dvec3 up = glm::dmat3(w) * glm::dvec3(0, 1, 0);
    if (!(glm::length(forward) > 0.0) || !(glm::length(up) > 0.0) || !(glm::length(glm::cross(forward, up)) > 0.0))
      c.fail(idx("nodes", cameraNode->node), "degenerate transform for a camera");
    forward = glm::normalize(forward);
    if (gc.type == "orthographic") {
      const double xmag = gc.orthographic.xmag, ymag = gc.orthographic.ymag;
      if (!(std::isfinite(xmag) && xmag != 0.0)) c.fail(cp + ".orthographic.xmag", "must be a non-zero number");
      if (!(std::isfinite(ymag) && ymag != 0.0)) c.fail(cp + ".orthographic.ymag", "must be a non-zero number");
      scene.camera.from = glm::vec3(eye);
      scene.camera.to = glm::vec3(eye + forward);
      scene.camera.up = glm::vec3(glm::normalize(up));
      scene.camera.projection = Projection::Orthographic;
      scene.camera.orthoHeight = float(2.0 * std::abs(ymag));  // the view spans ±ymag, ±xmag
      scene.image.height = std::clamp(int(std::lround(640.0 * std::abs(ymag / xmag))), 1, 16384);
    } else {
      const double yfov = gc.perspective.yfov;
      if (!(yfov > 0.0 && yfov < std::numbers::pi)) c.fail(cp + ".perspective.yfov", "must be in (0, π)");
      scene.camera.from = glm::vec3(eye);
      scene.camera.to = glm::vec3(eye + forward);
      scene.camera.up = glm::vec3(glm::normalize(up));
      scene.camera.fovY = float(yfov * 180.0 / std::numbers::pi);
      const double aspect = gc.perspective.aspectRatio;
      if (std::isfinite(aspect) && aspect > 0.0)
        scene.image.height = std::clamp(int(std::lround(640.0 / aspect)), 1, 16384);
    }
  } else {
    frame(45.0);
  }

  if (scene.lights.empty()) {
    PointLight headlight;
    headlight.position = scene.camera.from;
    headlight.intensity = Color(1.0f);
    headlight.attenuation = {1, 0, 0};
    scene.lights.push_back(headlight);
  }
  return scene;
}

}  // namespace

Scene loadGltf(const fs::path& file, std::vector<std::string>& warnings, const GltfLoadOptions& options) {
  Scene scene = loadGltfFile(file, warnings, options);
  // The file's bytes, tinygltf's copy of its buffers and our decoded accessors are freed by now,
  // but glibc keeps the pages: about 18 bytes per triangle of a 1M-triangle GLB. Hand them back.
  malloc_trim(0);
  return scene;
}

}  // namespace rt
