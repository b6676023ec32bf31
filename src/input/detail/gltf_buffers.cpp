// glTF accessors decoded from buffer bytes (strides, normalised integers, sparse substitution) and
// a primitive's geometry read through them; everything that reads buffer bytes checks them first.
#include "gltf_buffers.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <memory>
#include <new>
#include <stdexcept>
#include <type_traits>

namespace rt::gltf {
namespace {

// An accessor without a bufferView (zeros, maybe sparse) has no bytes to bound its count.
constexpr size_t kMaxUnbackedCount = kMaxUnbackedElements;

const std::vector<int> kFloatAndQuantized = {
    TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_COMPONENT_TYPE_BYTE,
    TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_COMPONENT_TYPE_SHORT,
    TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT};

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
  if constexpr (std::is_same_v<Out, glm::dvec3>)
    out[i][int(k)] = v;
  else
    out[i * n + k] = Out(v);
}
template <class Out>
constexpr size_t slotsPerElement(size_t n) {
  return std::is_same_v<Out, glm::dvec3> ? 1 : n;
}

// count elements of n components, `stride` bytes apart from `data`, decoded into out: decode()
// with its switch taken once per accessor instead of once per component.
template <class Raw, class Out>
void decodeRun(const unsigned char* data, size_t stride, size_t count, size_t n, bool normalized,
               Out* out) {
  for (size_t i = 0; i < count; ++i)
    for (size_t k = 0; k < n; ++k)
      put(out, i, k, n, decodeAs<Raw>(data + i * stride + k * sizeof(Raw), normalized));
}

// Only the component types a reader of Out permits (permittedAccessor has checked them) are
// decoded into it: indices (uint32_t) are unsigned 8-, 16- or 32-bit integers; attributes (double,
// dvec3) floats or 8- and 16-bit integers. No reader permits INT.
template <class Out>
void decodeAll(const ByteRange& r, size_t count, size_t n, int componentType, bool normalized,
               Out* out) {
  if constexpr (std::is_same_v<Out, uint32_t>) {
    switch (componentType) {
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
        return decodeRun<uint8_t>(r.data, r.stride, count, n, normalized, out);
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
        return decodeRun<uint16_t>(r.data, r.stride, count, n, normalized, out);
      default: return decodeRun<uint32_t>(r.data, r.stride, count, n, false, out);  // UNSIGNED_INT
    }
  } else {
    switch (componentType) {
      case TINYGLTF_COMPONENT_TYPE_BYTE:
        return decodeRun<int8_t>(r.data, r.stride, count, n, normalized, out);
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
        return decodeRun<uint8_t>(r.data, r.stride, count, n, normalized, out);
      case TINYGLTF_COMPONENT_TYPE_SHORT:
        return decodeRun<int16_t>(r.data, r.stride, count, n, normalized, out);
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
        return decodeRun<uint16_t>(r.data, r.stride, count, n, normalized, out);
      default: return decodeRun<float>(r.data, r.stride, count, n, false, out);  // FLOAT
    }
  }
}

const tinygltf::Accessor& existingAccessor(const Context& c, int index,
                                           const std::string& referrer) {
  if (index < 0 || size_t(index) >= c.model.accessors.size())
    c.fail(referrer, "accessor " + std::to_string(index) + " does not exist (" +
                         std::to_string(c.model.accessors.size()) + " accessors)");
  return c.model.accessors[size_t(index)];
}

// Accessor `index`, of a type and component type the referrer permits.
const tinygltf::Accessor& permittedAccessor(const Context& c, int index,
                                            const std::string& referrer,
                                            const std::vector<int>& types,
                                            const std::vector<int>& allowed) {
  const tinygltf::Accessor& a = existingAccessor(c, index, referrer);
  const std::string path = idx("accessors", size_t(index));
  if (std::find(types.begin(), types.end(), a.type) == types.end())
    c.fail(path, "type " + std::to_string(a.type) + " not allowed for " + referrer);
  if (std::find(allowed.begin(), allowed.end(), a.componentType) == allowed.end())
    c.fail(path,
           "componentType " + std::to_string(a.componentType) + " not allowed for " + referrer);
  if (a.normalized && (a.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT ||
                       a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT ||
                       a.componentType == TINYGLTF_COMPONENT_TYPE_INT))
    c.fail(path, "normalized is only allowed for 8- and 16-bit components");
  return a;
}

// The elements of an accessor with a bufferView: n components of `size` bytes each.
template <class Out>
std::vector<Out> readBacked(const Context& c, const tinygltf::Accessor& a, const std::string& path,
                            size_t n, size_t size) {
  const auto& m = c.model;
  const size_t elementSize = n * size;
  const auto viewIndex = size_t(a.bufferView);
  // The spec aligns each component to its size, in the view and in the buffer.
  if (a.byteOffset % size != 0)
    c.fail(path + ".byteOffset", std::to_string(a.byteOffset) +
                                     " is not a multiple of the component size " +
                                     std::to_string(size));
  if (viewIndex < m.bufferViews.size() &&
      (m.bufferViews[viewIndex].byteOffset + a.byteOffset) % size != 0)
    c.fail(path, "bufferViews[" + std::to_string(viewIndex) + "].byteOffset + byteOffset = " +
                     std::to_string(m.bufferViews[viewIndex].byteOffset + a.byteOffset) +
                     " is not a multiple of the component size " + std::to_string(size));
  size_t stride = elementSize;
  if (viewIndex < m.bufferViews.size() && m.bufferViews[viewIndex].byteStride != 0) {
    stride = m.bufferViews[viewIndex].byteStride;
    if (stride % size != 0 || stride < elementSize)
      c.fail(idx("bufferViews", viewIndex),
             "byteStride " + std::to_string(stride) + " does not suit " + path);
  }
  const ByteRange r =
      checkedRange(c, path, a.bufferView, a.byteOffset, a.count, elementSize, stride);
  // count · elementSize fits the view, so this product cannot overflow
  c.chargeDecoded(path, a.count * slotsPerElement<Out>(n) * sizeof(Out));
  std::vector<Out> out(a.count * slotsPerElement<Out>(n));
  decodeAll(r, a.count, n, a.componentType, a.normalized, out.data());
  return out;
}

// The zeros of an accessor without a bufferView, bounded in elements and in values: 2^24 MAT4
// zeros would be 2 GiB of doubles.
template <class Out>
std::vector<Out> unbackedZeros(const Context& c, const tinygltf::Accessor& a,
                               const std::string& path, size_t n) {
  if (a.count > kMaxUnbackedCount || a.count * n > 3 * kMaxUnbackedCount)
    c.fail(path, "count " + std::to_string(a.count) + " without a bufferView exceeds " +
                     std::to_string(a.count > kMaxUnbackedCount ? kMaxUnbackedCount
                                                                : 3 * kMaxUnbackedCount / n));
  if (a.count > kMaxUnbackedElements - c.unbackedElements)
    c.fail(path, "count " + std::to_string(a.count) +
                     " without a bufferView: the file's accessors without one would hold more "
                     "than " +
                     std::to_string(kMaxUnbackedElements) + " elements");
  c.chargeDecoded(path, a.count * slotsPerElement<Out>(n) * sizeof(Out));
  c.unbackedElements += a.count;
  return std::vector<Out>(a.count * slotsPerElement<Out>(n), Out(0));
}

// Overwrites the elements a sparse accessor names with its values.
template <class Out>
void applySparse(const Context& c, const tinygltf::Accessor& a, const std::string& path, size_t n,
                 size_t size, Out* out) {
  const std::string sp = path + ".sparse";
  if (a.sparse.count < 1 || size_t(a.sparse.count) > a.count)
    c.fail(sp, "count " + std::to_string(a.sparse.count) + " not in [1, " +
                   std::to_string(a.count) + "]");
  const auto count = size_t(a.sparse.count);
  const int it = a.sparse.indices.componentType;
  if (it != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE && it != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
      it != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
    c.fail(sp + ".indices",
           "componentType " + std::to_string(it) + " is not an unsigned integer type");
  if (a.sparse.indices.byteOffset < 0 || a.sparse.values.byteOffset < 0)
    c.fail(sp, "negative byteOffset");
  const size_t isize = size_t(componentSize(it));
  if (size_t(a.sparse.indices.byteOffset) % isize != 0)
    c.fail(sp + ".indices.byteOffset", std::to_string(a.sparse.indices.byteOffset) +
                                           " is not a multiple of the component size " +
                                           std::to_string(isize));
  if (size_t(a.sparse.values.byteOffset) % size != 0)
    c.fail(sp + ".values.byteOffset", std::to_string(a.sparse.values.byteOffset) +
                                          " is not a multiple of the component size " +
                                          std::to_string(size));
  const size_t elementSize = n * size;
  const ByteRange ir = checkedRange(c, sp + ".indices", a.sparse.indices.bufferView,
                                    size_t(a.sparse.indices.byteOffset), count, isize, isize);
  const ByteRange vr =
      checkedRange(c, sp + ".values", a.sparse.values.bufferView,
                   size_t(a.sparse.values.byteOffset), count, elementSize, elementSize);
  for (size_t s = 0; s < count; ++s) {
    const auto target = size_t(decode(ir.data + s * isize, it, false));
    if (target >= a.count)
      c.fail(sp + ".indices", "index " + std::to_string(target) + " out of range (count " +
                                  std::to_string(a.count) + ")");
    for (size_t k = 0; k < n; ++k)
      put(out, target, k, n,
          decode(vr.data + s * elementSize + k * size, a.componentType, a.normalized));
  }
}

// A vertex attribute must have one element per vertex.
void checkPerVertex(const Context& c, int accessor, const std::string& path, size_t vertexCount) {
  if (existingAccessor(c, accessor, path).count != vertexCount)
    c.fail(path, "count differs from POSITION's (" + std::to_string(vertexCount) + ")");
}

// What a primitive derives from an accessor (or an index list), kept once per file under `key`.
template <class T>
struct Derived {
  std::vector<T> values;
  bool bad = false;  // the values needed repair or were refused (each reader warns)
};

template <class T>
const Derived<T>* findDerived(const Context& c, const std::string& key) {
  const auto hit = c.decoded.find(key);
  return hit == c.decoded.end() ? nullptr : static_cast<const Derived<T>*>(hit->second.get());
}

template <class T>
const Derived<T>& keepDerived(const Context& c, const std::string& key, Derived<T>&& d) {
  auto shared = std::make_shared<const Derived<T>>(std::move(d));
  c.decoded.emplace(key, shared);
  return *shared;
}

// The accessor's doubles are needed only until converted: forgotten, so they are not kept too.
void forgetDoubles(const Context& c, int accessor) {
  c.decoded.erase(idx("accessors", size_t(accessor)) + " as double");
}

void readNormals(const Context& c, int accessor, const std::string& path, Geometry& g) {
  checkPerVertex(c, accessor, path, g.positions->size());
  const std::vector<glm::dvec3>& normals = readAccessor<glm::dvec3>(
      c, accessor, path, {TINYGLTF_TYPE_VEC3},
      {TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_COMPONENT_TYPE_BYTE, TINYGLTF_COMPONENT_TYPE_SHORT});
  g.normals = &normals;
  for (const glm::dvec3& n : normals)
    if (!std::isfinite(n.x) || !std::isfinite(n.y) || !std::isfinite(n.z)) {
      g.badNormals = true;
      break;
    }
}

// COLOR_0's RGB (its alpha ignored); none, with a warning, when any is negative or non-finite.
const std::vector<Color>* readColors(const Context& c, int accessor, const std::string& path,
                                     size_t vertexCount) {
  checkPerVertex(c, accessor, path, vertexCount);
  const std::string key = idx("accessors", size_t(accessor)) + " as colours";
  const Derived<Color>* d = findDerived<Color>(c, key);
  if (!d) {
    const int type = c.model.accessors[size_t(accessor)].type;
    const std::vector<double>& v =
        readAccessor(c, accessor, path, {TINYGLTF_TYPE_VEC3, TINYGLTF_TYPE_VEC4},
                     {TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE,
                      TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT});
    const size_t n = type == TINYGLTF_TYPE_VEC4 ? 4 : 3;
    Derived<Color> colors;
    c.chargeDecoded(path, vertexCount * sizeof(Color));
    colors.values.resize(vertexCount);
    for (size_t i = 0; i < vertexCount; ++i) {
      Color& out = colors.values[i];
      for (int k = 0; k < 3; ++k) {
        const double x = v[n * i + size_t(k)];
        if (!(x >= 0.0 && x <= 3.4e38)) colors.bad = true;
        out[k] = float(x);
      }
    }
    if (colors.bad) colors.values.clear();
    forgetDoubles(c, accessor);
    d = &keepDerived(c, key, std::move(colors));
  }
  if (!d->bad) return &d->values;
  c.warn(path + ": negative or non-finite colours; COLOR_0 ignored");
  return nullptr;
}

// A TEXCOORD_n set, with non-finite (or beyond ±1e30) coordinates replaced by 0 and a warning.
const std::vector<glm::vec2>* readTexcoords(const Context& c, int accessor, const std::string& path,
                                            size_t vertexCount) {
  checkPerVertex(c, accessor, path, vertexCount);
  const std::string key = idx("accessors", size_t(accessor)) + " as texcoords";
  const Derived<glm::vec2>* d = findDerived<glm::vec2>(c, key);
  if (!d) {
    const std::vector<double>& v =
        readAccessor(c, accessor, path, {TINYGLTF_TYPE_VEC2}, kFloatAndQuantized);
    Derived<glm::vec2> out;
    c.chargeDecoded(path, vertexCount * sizeof(glm::vec2));
    out.values.resize(vertexCount);
    for (size_t i = 0; i < vertexCount; ++i) {
      for (int k = 0; k < 2; ++k) {
        const double x = v[2 * i + size_t(k)];
        const bool usable = std::isfinite(x) && std::abs(x) <= 1e30;
        out.bad |= !usable;
        out.values[i][k] = usable ? float(x) : 0.0f;
      }
    }
    forgetDoubles(c, accessor);
    d = &keepDerived(c, key, std::move(out));
  }
  if (d->bad) c.warn(path + ": non-finite texture coordinates replaced by 0");
  return &d->values;
}

// The primitive's indices, each checked against the vertex count (none: 0, 1, 2, ... implied).
const std::vector<uint32_t>* checkedIndices(const Context& c, const tinygltf::Primitive& prim,
                                            const std::string& path, size_t vertexCount) {
  if (prim.indices < 0) return nullptr;
  const std::string ip = path + ".indices";
  const std::vector<uint32_t>& seq = readAccessor<uint32_t>(
      c, prim.indices, ip, {TINYGLTF_TYPE_SCALAR},
      {TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT,
       TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT});
  if (c.model.accessors[size_t(prim.indices)].normalized)
    c.fail(idx("accessors", size_t(prim.indices)), "indices must not be normalized");
  for (size_t i = 0; i < seq.size(); ++i)
    if (seq[i] >= vertexCount)
      c.fail(ip, "index " + std::to_string(seq[i]) + " at " + std::to_string(i) +
                     " out of range (" + std::to_string(vertexCount) + " vertices)");
  return &seq;
}

// Triangles from the vertex sequence (the indices, or 0 … count − 1 without) by the primitive's
// mode (triangles, a strip or a fan), charged to the budget before they are allocated.
std::vector<glm::uvec3> assembleTriangles(const Context& c, const std::string& path,
                                          const std::vector<uint32_t>* indices, size_t count,
                                          int mode) {
  auto at = [&](size_t i) { return indices ? (*indices)[i] : uint32_t(i); };
  size_t n = 0;
  if (mode == TINYGLTF_MODE_TRIANGLES)
    n = count / 3;
  else if (count >= 3 &&
           (mode == TINYGLTF_MODE_TRIANGLE_STRIP || mode == TINYGLTF_MODE_TRIANGLE_FAN))
    n = count - 2;
  c.chargeDecoded(path, n * sizeof(glm::uvec3));
  std::vector<glm::uvec3> triangles;
  triangles.reserve(n);
  if (mode == TINYGLTF_MODE_TRIANGLES) {
    for (size_t i = 0; i + 2 < count; i += 3) triangles.emplace_back(at(i), at(i + 1), at(i + 2));
  } else if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
    // Spec: triangle i is {v_i, v_(i+1+i%2), v_(i+2−i%2)}: every other one reversed, one winding.
    for (size_t i = 0; i + 2 < count; ++i)
      triangles.emplace_back(at(i), at(i + 1 + i % 2), at(i + 2 - i % 2));
  } else if (mode == TINYGLTF_MODE_TRIANGLE_FAN) {
    // Spec: triangle i is {v_(i+1), v_(i+2), v_0}.
    for (size_t i = 0; i + 2 < count; ++i) triangles.emplace_back(at(i + 1), at(i + 2), at(0));
  }
  return triangles;
}

// The primitive's triangles, assembled once per (indices, mode, vertex count) in the file.
const std::vector<glm::uvec3>& primitiveTriangles(const Context& c, const tinygltf::Primitive& prim,
                                                  const std::string& path, int positions,
                                                  size_t vertexCount) {
  const int mode = prim.mode < 0 ? TINYGLTF_MODE_TRIANGLES : prim.mode;
  const std::string key =
      "triangles of " +
      (prim.indices < 0 ? "the vertices of " + idx("accessors", size_t(positions))
                        : idx("accessors", size_t(prim.indices)) + " over " +
                              std::to_string(vertexCount) + " vertices") +
      " in mode " + std::to_string(mode);
  if (const Derived<glm::uvec3>* d = findDerived<glm::uvec3>(c, key)) return d->values;
  const std::vector<uint32_t>* indices = checkedIndices(c, prim, path, vertexCount);
  const size_t count = indices ? indices->size() : vertexCount;
  Derived<glm::uvec3> d{assembleTriangles(c, path, indices, count, mode)};
  return keepDerived(c, key, std::move(d)).values;
}

}  // namespace

ByteRange checkedRange(const Context& c, const std::string& path, int viewIndex, size_t offset,
                       size_t count, size_t elementSize, size_t stride) {
  const auto& m = c.model;
  if (viewIndex < 0 || size_t(viewIndex) >= m.bufferViews.size())
    c.fail(path, "bufferView " + std::to_string(viewIndex) + " does not exist (" +
                     std::to_string(m.bufferViews.size()) + " buffer views)");
  const tinygltf::BufferView& view = m.bufferViews[size_t(viewIndex)];
  const std::string viewPath = idx("bufferViews", size_t(viewIndex));
  if (view.buffer < 0 || size_t(view.buffer) >= c.buffers.size())
    c.fail(viewPath, "buffer " + std::to_string(view.buffer) + " does not exist");
  const size_t bufferSize = c.buffers[size_t(view.buffer)].size;
  if (view.byteOffset > bufferSize || view.byteLength > bufferSize - view.byteOffset)
    c.fail(viewPath, "bytes [" + std::to_string(view.byteOffset) + ", +" +
                         std::to_string(view.byteLength) + ") run past the end of buffer " +
                         std::to_string(view.buffer) + " (" + std::to_string(bufferSize) +
                         " bytes)");
  if (count > 0) {
    // offset + (count − 1)·stride + elementSize ≤ byteLength, without overflow.
    const size_t length = view.byteLength;
    bool fits = offset <= length && elementSize <= length - offset;
    if (fits && count > 1) {
      const size_t room = length - offset - elementSize;
      fits = stride == 0 || (count - 1) <= room / stride;
    }
    if (!fits)
      c.fail(path, std::to_string(count) + " elements of " + std::to_string(elementSize) +
                       " bytes, stride " + std::to_string(stride) + ", from byte " +
                       std::to_string(offset) + " run past the end of " + viewPath + " (" +
                       std::to_string(length) + " bytes)");
  }
  return {c.buffers[size_t(view.buffer)].data + view.byteOffset + offset, stride};
}

namespace {

// Accessor a's elements, read from its bufferView or zeros, sparse values applied.
template <class Out>
std::vector<Out> decodeAccessor(const Context& c, const tinygltf::Accessor& a,
                                const std::string& path, size_t n, size_t size) {
  std::vector<Out> out;
  if constexpr (std::is_same_v<Out, uint32_t>) {
    // Indices: tinygltf refuses a primitive whose indices accessor has no bufferView ("invalid
    // bufferView") before this runs; an index list of zeros would make no triangle anyway.
    if (a.bufferView < 0) c.fail(path, "indices need a bufferView");
    out = readBacked<Out>(c, a, path, n, size);
  } else {
    out = a.bufferView >= 0 ? readBacked<Out>(c, a, path, n, size)
                            : unbackedZeros<Out>(c, a, path, n);
  }
  if (a.sparse.isSparse) applySparse(c, a, path, n, size, out.data());
  return out;
}

template <class Out>
const char* elementKind() {
  if constexpr (std::is_same_v<Out, glm::dvec3>) return "dvec3";
  if constexpr (std::is_same_v<Out, uint32_t>) return "uint32";
  return "double";
}

}  // namespace

template <class Out>
const std::vector<Out>& readAccessor(const Context& c, int index, const std::string& referrer,
                                     const std::vector<int>& types,
                                     const std::vector<int>& allowed) {
  const tinygltf::Accessor& a = permittedAccessor(c, index, referrer, types, allowed);
  const std::string path = idx("accessors", size_t(index));
  const std::string key = path + " as " + elementKind<Out>();
  if (const auto hit = c.decoded.find(key); hit != c.decoded.end())
    return *static_cast<const std::vector<Out>*>(hit->second.get());
  const size_t n = size_t(componentCount(a.type));
  if (std::is_same_v<Out, glm::dvec3> && n != 3)
    throw std::logic_error("readAccessor<dvec3> on a non-VEC3 accessor");
  const size_t size = size_t(componentSize(a.componentType));
  std::vector<Out> out;
  try {
    out = decodeAccessor<Out>(c, a, path, n, size);
  } catch (const std::bad_alloc&) {
    c.fail(path, "out of memory decoding " + std::to_string(a.count) + " elements");
  }
  auto shared = std::make_shared<const std::vector<Out>>(std::move(out));
  c.decoded.emplace(key, shared);
  return *shared;
}

// EXT_mesh_gpu_instancing's attributes (gltf_nodes.cpp); the other element types are read here
// only.
template const std::vector<double>& readAccessor<double>(const Context&, int, const std::string&,
                                                         const std::vector<int>&,
                                                         const std::vector<int>&);

Geometry readGeometry(const Context& c, size_t meshIndex, size_t primIndex) {
  const tinygltf::Primitive& prim = c.model.meshes[meshIndex].primitives[primIndex];
  const std::string path = idx("meshes", meshIndex) + "." + idx("primitives", primIndex);
  Geometry g;
  const auto pos = prim.attributes.find("POSITION");
  if (pos == prim.attributes.end()) c.fail(path + ".attributes", "no POSITION");
  const std::string posPath = path + ".attributes.POSITION";
  g.positions =
      &readAccessor<glm::dvec3>(c, pos->second, posPath, {TINYGLTF_TYPE_VEC3}, kFloatAndQuantized);
  if (g.positions->size() > UINT32_MAX) c.fail(posPath, "more than 2^32 vertices");
  const size_t vertexCount = g.positions->size();

  if (const auto nor = prim.attributes.find("NORMAL"); nor != prim.attributes.end())
    readNormals(c, nor->second, path + ".attributes.NORMAL", g);
  if (const auto col = prim.attributes.find("COLOR_0"); col != prim.attributes.end())
    g.colors = readColors(c, col->second, path + ".attributes.COLOR_0", vertexCount);
  for (int set = 0; set < 2; ++set) {
    const std::string key = "TEXCOORD_" + std::to_string(set);
    if (const auto tc = prim.attributes.find(key); tc != prim.attributes.end())
      g.texcoords[set] = readTexcoords(c, tc->second, path + ".attributes." + key, vertexCount);
  }
  // TANGENT only where a normal texture will use it.
  const auto tan = prim.attributes.find("TANGENT");
  if (tan != prim.attributes.end() && prim.material >= 0 &&
      size_t(prim.material) < c.model.materials.size() &&
      c.model.materials[size_t(prim.material)].normalTexture.index >= 0) {
    const std::string tanPath = path + ".attributes.TANGENT";
    checkPerVertex(c, tan->second, tanPath, vertexCount);
    g.tangents = &readAccessor<double>(c, tan->second, tanPath, {TINYGLTF_TYPE_VEC4},
                                       {TINYGLTF_COMPONENT_TYPE_FLOAT});
  }
  g.triangles = &primitiveTriangles(c, prim, path, pos->second, vertexCount);
  return g;
}

}  // namespace rt::gltf
