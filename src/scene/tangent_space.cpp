#include "tangent_space.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>

#include <glm/geometric.hpp>

#include "tangent_frame.h"

namespace rt {
namespace {

constexpr uint32_t kNone = UINT32_MAX;

// Triangle flags, as mikktspace.c names them.
constexpr uint8_t kDegenerate = 1;        // two corners at the same position
constexpr uint8_t kGroupWithAny = 2;      // no usable uv derivatives: joins any neighbour's group
constexpr uint8_t kOrientPreserving = 4;  // positive uv area (in the flipped, v-up uv)

uint32_t next(uint32_t corner) { return corner % 3 == 2 ? corner - 2 : corner + 1; }
uint32_t prev(uint32_t corner) { return corner % 3 == 0 ? corner + 2 : corner - 1; }

// mikktspace.c's tests: a value counts as zero up to the smallest normal float.
bool notZero(float x) { return std::fabs(x) > FLT_MIN; }
bool notZero(const glm::vec3& v) { return notZero(v.x) || notZero(v.y) || notZero(v.z); }
glm::vec3 normalizedIfNotZero(const glm::vec3& v) {
  return notZero(v) ? v * (1.0f / glm::length(v)) : v;
}
glm::vec3 tangentPlaneUnit(const glm::vec3& v, const glm::vec3& n) {
  return normalizedIfNotZero(v - glm::dot(n, v) * n);
}

// The mesh as MikkTSpace sees it: corners, their welded vertices and the triangles' frames.
struct Mesh {
  std::span<const glm::vec3> positions, normals;
  std::span<const glm::vec2> uvs;
  std::vector<uint32_t> vertex;    // per corner: the caller's vertex index
  std::vector<uint32_t> welded;    // per corner: the smallest vertex index of equal value
  std::vector<uint8_t> flags;      // per triangle
  std::vector<glm::vec3> dpdu;     // per triangle: unit ∂p/∂u, 0 where it has none
  std::vector<uint32_t> neighbor;  // per corner: the triangle across the edge to the next corner
  uint32_t vertexCount = 0;

  glm::vec3 position(uint32_t corner) const { return positions[vertex[corner]]; }
  glm::vec3 normal(uint32_t corner) const { return normals[vertex[corner]]; }
  glm::vec2 uv(uint32_t corner) const {
    const glm::vec2 t = uvs[vertex[corner]];
    return {t.x, -t.y};  // glTF's v down the image to MikkTSpace's v up (tangent_space.h)
  }
};

void checkInput(std::span<const glm::vec3> positions, std::span<const glm::vec3> normals,
                std::span<const glm::vec2> uvs, std::span<const glm::uvec3> triangles) {
  if (normals.size() != positions.size() || uvs.size() != positions.size())
    throw std::invalid_argument("generateTangents: " + std::to_string(positions.size()) +
                                " positions, " + std::to_string(normals.size()) + " normals and " +
                                std::to_string(uvs.size()) + " uvs: one of each per vertex");
  if (positions.size() >= kNone || triangles.size() >= kNone / 3)
    throw std::invalid_argument("generateTangents: more than 2^32 - 1 vertices or corners");
  for (size_t t = 0; t < triangles.size(); ++t)
    for (int i = 0; i < 3; ++i)
      if (triangles[t][i] >= positions.size())
        throw std::invalid_argument("generateTangents: triangle " + std::to_string(t) +
                                    " names vertex " + std::to_string(triangles[t][i]) + " of " +
                                    std::to_string(positions.size()));
}

// A vertex's value as MikkTSpace compares it: position, normal and uv, with −0 as +0 (== welds
// them); empty if any is NaN (== welds it with nothing).
std::optional<std::array<uint32_t, 8>> weldKey(const Mesh& mesh, uint32_t v) {
  const glm::vec3 p = mesh.positions[v], n = mesh.normals[v];
  const glm::vec2 t = mesh.uvs[v];
  const std::array<float, 8> values{p.x, p.y, p.z, n.x, n.y, n.z, t.x, t.y};
  std::array<uint32_t, 8> bits;
  for (size_t i = 0; i < 8; ++i) {
    if (std::isnan(values[i])) return std::nullopt;
    bits[i] = std::bit_cast<uint32_t>(values[i] + 0.0f);  // −0 + 0 is +0
  }
  return bits;
}

uint64_t hashOf(const std::array<uint32_t, 8>& bits) {
  uint64_t h = 0x9e3779b97f4a7c15u;
  for (uint32_t b : bits) {
    h = (h ^ b) * 0xbf58476d1ce4e5b9u;
    h ^= h >> 31;
  }
  return h;
}

// Welds the referenced vertices by value, as MikkTSpace does. Vertices are sorted by a hash of
// their value and each run of one hash by the value itself: n log n whatever the values (a hash
// table could be flooded by a crafted file), and mostly 16-byte integer keys to sort.
void weld(Mesh& mesh) {
  struct Entry {
    uint64_t hash;
    uint32_t vertex;
  };
  std::vector<Entry> entries;
  std::vector<uint32_t> canonical(mesh.vertexCount, kNone);
  for (uint32_t v : mesh.vertex) {
    if (canonical[v] != kNone) continue;
    canonical[v] = v;  // its own until welded: also the answer for a NaN
    if (const auto key = weldKey(mesh, v)) entries.push_back({hashOf(*key), v});
  }
  std::sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) {
    return a.hash != b.hash ? a.hash < b.hash : a.vertex < b.vertex;
  });
  std::vector<std::pair<std::array<uint32_t, 8>, uint32_t>> run;
  for (size_t first = 0, last; first < entries.size(); first = last) {
    last = first + 1;
    while (last < entries.size() && entries[last].hash == entries[first].hash) ++last;
    if (last - first == 1) continue;
    run.clear();
    for (size_t i = first; i < last; ++i)
      run.emplace_back(*weldKey(mesh, entries[i].vertex), entries[i].vertex);
    std::sort(run.begin(), run.end());  // by value, then the smallest vertex first
    for (size_t i = 1; i < run.size(); ++i)
      if (run[i].first == run[i - 1].first) canonical[run[i].second] = canonical[run[i - 1].second];
  }
  mesh.welded.resize(mesh.vertex.size());
  for (size_t c = 0; c < mesh.vertex.size(); ++c) mesh.welded[c] = canonical[mesh.vertex[c]];
}

// Per triangle: degenerate or not, the uv orientation and the unit ∂p/∂u (MikkTSpace's eq. 18).
void evaluateTriangles(Mesh& mesh) {
  const size_t count = mesh.vertex.size() / 3;
  mesh.flags.assign(count, 0);
  mesh.dpdu.assign(count, glm::vec3(0.0f));
  for (uint32_t t = 0; t < count; ++t) {
    const uint32_t c = 3 * t;
    const glm::vec3 p1 = mesh.position(c), p2 = mesh.position(c + 1), p3 = mesh.position(c + 2);
    if (p1 == p2 || p1 == p3 || p2 == p3) {
      mesh.flags[t] = kDegenerate;
      continue;
    }
    const glm::vec2 t1 = mesh.uv(c), t2 = mesh.uv(c + 1), t3 = mesh.uv(c + 2);
    const float t21x = t2.x - t1.x, t21y = t2.y - t1.y;
    const float t31x = t3.x - t1.x, t31y = t3.y - t1.y;
    const glm::vec3 d1 = p2 - p1, d2 = p3 - p1;
    const float signedArea = t21x * t31y - t21y * t31x;  // twice the uv area
    const glm::vec3 os = t31y * d1 - t21y * d2;          // ∂p/∂u times signedArea
    const glm::vec3 ot = t21x * d2 - t31x * d1;          // ∂p/∂v times signedArea
    uint8_t flags = signedArea > 0 ? kOrientPreserving : 0;
    bool usable = false;
    if (notZero(signedArea)) {
      const float lengthS = glm::length(os), lengthT = glm::length(ot);
      const float sign = signedArea > 0 ? 1.0f : -1.0f;
      if (notZero(lengthS)) mesh.dpdu[t] = (sign / lengthS) * os;
      const float absArea = std::fabs(signedArea);
      usable = notZero(lengthS / absArea) && notZero(lengthT / absArea);
    }
    mesh.flags[t] = usable ? flags : uint8_t(flags | kGroupWithAny);
  }
}

// Pairs the edges of the non-degenerate triangles across welded vertices, as mikktspace.c does:
// edges of one vertex pair in triangle order, each taking the first later one of the opposite
// direction still free (a non-manifold edge pairs off in that order). Edges are bucketed by their
// smaller vertex (a counting sort), then sorted by the larger and the corner; in each run of one
// pair, a queue of the waiting edges of one direction gives that greedy pairing in linear time.
void findNeighbors(Mesh& mesh) {
  const auto good = [&](uint32_t corner) { return (mesh.flags[corner / 3] & kDegenerate) == 0; };
  const auto low = [&](uint32_t c) { return std::min(mesh.welded[c], mesh.welded[next(c)]); };
  const auto high = [&](uint32_t c) { return std::max(mesh.welded[c], mesh.welded[next(c)]); };
  const uint32_t corners = uint32_t(mesh.vertex.size());
  std::vector<uint32_t> start(size_t(mesh.vertexCount) + 1, 0);
  for (uint32_t c = 0; c < corners; ++c)
    if (good(c)) ++start[low(c) + 1];
  for (size_t v = 0; v < mesh.vertexCount; ++v) start[v + 1] += start[v];
  std::vector<uint32_t> edges(start.back());
  {
    std::vector<uint32_t> fill(start.begin(), start.end() - 1);
    for (uint32_t c = 0; c < corners; ++c)
      if (good(c)) edges[fill[low(c)]++] = c;
  }
  mesh.neighbor.assign(corners, kNone);
  std::vector<uint32_t> waiting;
  for (size_t v = 0; v < mesh.vertexCount; ++v) {
    const auto first = edges.begin() + start[v], last = edges.begin() + start[v + 1];
    std::sort(first, last, [&](uint32_t a, uint32_t b) {
      return high(a) != high(b) ? high(a) < high(b) : a < b;
    });
    for (auto run = first; run != last;) {
      auto end = run;
      while (end != last && high(*end) == high(*run)) ++end;
      waiting.clear();
      size_t head = 0;
      bool waitingForward = false;
      for (auto e = run; e != end; ++e) {
        const bool forward = mesh.welded[*e] < mesh.welded[next(*e)];
        if (head < waiting.size() && waitingForward != forward) {
          const uint32_t other = waiting[head++];
          mesh.neighbor[other] = *e / 3;
          mesh.neighbor[*e] = other / 3;
        } else {
          if (head == waiting.size()) waiting.clear(), head = 0;
          waiting.push_back(*e);
          waitingForward = forward;
        }
      }
      run = end;
    }
  }
}

// The corner of triangle t at welded vertex v (each non-degenerate triangle has one at most).
uint32_t cornerAt(const Mesh& mesh, uint32_t t, uint32_t v) {
  for (uint32_t c = 3 * t; c < 3 * t + 3; ++c)
    if (mesh.welded[c] == v) return c;
  return kNone;
}

// MikkTSpace's tangent of a group: the members' ∂p/∂u in the tangent plane, weighted by the
// angle of each triangle at the group's vertex (triangles without usable uv weigh nothing),
// summed in triangle order as mikktspace.c sums its sorted subgroup.
glm::vec3 groupTangent(const Mesh& mesh, std::vector<uint32_t>& members) {
  std::sort(members.begin(), members.end());
  glm::vec3 sum(0.0f);
  for (uint32_t c : members) {
    if (mesh.flags[c / 3] & kGroupWithAny) continue;
    const glm::vec3 n = mesh.normal(c);
    const glm::vec3 dpdu = tangentPlaneUnit(mesh.dpdu[c / 3], n);
    const glm::vec3 p = mesh.position(c);
    const glm::vec3 e1 = tangentPlaneUnit(mesh.position(prev(c)) - p, n);
    const glm::vec3 e2 = tangentPlaneUnit(mesh.position(next(c)) - p, n);
    const float cosine = std::clamp(glm::dot(e1, e2), -1.0f, 1.0f);
    sum += float(std::acos(double(cosine))) * dpdu;
  }
  return normalizedIfNotZero(sum);
}

// Grows the smoothing groups (mikktspace.c's Build4RuleGroups): from each unassigned corner of a
// triangle with usable uv, around its welded vertex through shared edges, as long as the uv
// orientation agrees; a triangle without usable uv takes the orientation of the first group to
// reach it. The walk is mikktspace.c's recursion in the same order, on a stack of our own (a fan
// of a million triangles would overflow the thread's). Writes each group's frame to its corners.
void buildGroups(Mesh& mesh, std::vector<glm::vec4>& out) {
  const uint32_t corners = uint32_t(mesh.vertex.size());
  std::vector<uint32_t> group(corners, kNone), members, stack;
  uint32_t groups = 0;
  for (uint32_t seed = 0; seed < corners; ++seed) {
    if ((mesh.flags[seed / 3] & (kDegenerate | kGroupWithAny)) || group[seed] != kNone) continue;
    const uint32_t id = groups++, vertex = mesh.welded[seed];
    const bool orient = mesh.flags[seed / 3] & kOrientPreserving;
    group[seed] = id;
    members.assign(1, seed);
    stack.clear();
    stack.push_back(mesh.neighbor[prev(seed)]);
    stack.push_back(mesh.neighbor[seed]);
    while (!stack.empty()) {
      const uint32_t t = stack.back();
      stack.pop_back();
      if (t == kNone) continue;
      const uint32_t c = cornerAt(mesh, t, vertex);
      if (c == kNone || group[c] != kNone) continue;
      uint8_t& flags = mesh.flags[t];
      if ((flags & kGroupWithAny) && group[3 * t] == kNone && group[3 * t + 1] == kNone &&
          group[3 * t + 2] == kNone)
        flags = orient ? (flags | kOrientPreserving) : (flags & ~kOrientPreserving);
      if (bool(flags & kOrientPreserving) != orient) continue;
      group[c] = id;
      members.push_back(c);
      stack.push_back(mesh.neighbor[prev(c)]);
      stack.push_back(mesh.neighbor[c]);
    }
    const glm::vec4 frame(groupTangent(mesh, members), orient ? 1.0f : -1.0f);
    for (uint32_t c : members) out[c] = frame;
  }
}

// A degenerate triangle's corner takes the frame of the first non-degenerate corner at its welded
// vertex (mikktspace.c's DegenEpilogue, in linear time).
void copyToDegenerate(const Mesh& mesh, std::vector<glm::vec4>& out) {
  std::vector<uint32_t> first(mesh.vertexCount, kNone);
  const uint32_t corners = uint32_t(mesh.vertex.size());
  for (uint32_t c = 0; c < corners; ++c)
    if (!(mesh.flags[c / 3] & kDegenerate) && first[mesh.welded[c]] == kNone)
      first[mesh.welded[c]] = c;
  for (uint32_t c = 0; c < corners; ++c)
    if ((mesh.flags[c / 3] & kDegenerate) && first[mesh.welded[c]] != kNone)
      out[c] = out[first[mesh.welded[c]]];
}

// Every tangent unit and in its corner's tangent plane: rounding removed, and a frame for the
// corners MikkTSpace leaves with a zero tangent or its (1, 0, 0) default.
void orthonormalize(const Mesh& mesh, std::vector<glm::vec4>& out) {
  for (size_t c = 0; c < out.size(); ++c) {
    glm::vec3 n = mesh.normal(uint32_t(c));
    const float length = glm::length(n);
    if (!(length > FLT_MIN) || !std::isfinite(length)) {
      out[c] = glm::vec4(1.0f, 0.0f, 0.0f, out[c].w);
      continue;
    }
    n /= length;
    const glm::vec3 t = glm::vec3(out[c]) - glm::dot(n, glm::vec3(out[c])) * n;
    const float tLength = glm::length(t);
    glm::vec3 unit = t / tLength;
    if (!(tLength > 1e-6f) || !std::isfinite(tLength)) {
      glm::vec3 bitangent;
      tangentFrame(n, unit, bitangent);
    }
    out[c] = glm::vec4(unit, out[c].w);
  }
}

}  // namespace

std::vector<glm::vec4> generateTangents(std::span<const glm::vec3> positions,
                                        std::span<const glm::vec3> normals,
                                        std::span<const glm::vec2> uvs,
                                        std::span<const glm::uvec3> triangles) {
  checkInput(positions, normals, uvs, triangles);
  Mesh mesh{positions, normals, uvs, {}, {}, {}, {}, {}, uint32_t(positions.size())};
  mesh.vertex.resize(triangles.size() * 3);
  for (size_t t = 0; t < triangles.size(); ++t)
    for (int i = 0; i < 3; ++i) mesh.vertex[3 * t + i] = triangles[t][i];
  weld(mesh);
  evaluateTriangles(mesh);
  findNeighbors(mesh);
  std::vector<glm::vec4> out(mesh.vertex.size(), glm::vec4(1.0f, 0.0f, 0.0f, -1.0f));
  buildGroups(mesh, out);
  copyToDegenerate(mesh, out);
  orthonormalize(mesh, out);
  return out;
}

}  // namespace rt
