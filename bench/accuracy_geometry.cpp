// Builds the triangle configurations of rt_accuracy_bench's study (a) and the rays aimed at them.
//
// Geometry of (a). Each configuration (a quad of two triangles sharing an edge, a closed fan of
// triangles around a vertex, or one triangle) lives in its own cube of side 4 of an 8×8×8 lattice
// centred on the offset point (O, O, O), O ∈ {0, 1e2, 1e4, 1e5}: its vertices within 0.5 of the
// cube's centre and its rays' origins within 1.75, so a ray's segment up to its target never
// leaves the cube and no other configuration can stand in its way. One Embree scene holds one
// lattice (512 configurations). Local coordinates lie on a 2⁻¹¹ grid and edge parameters are
// k/256 in [0.1, 0.9]: at offset 0 the target point on the edge is then a float exactly and so is
// d = P − o, so the ray passes exactly through the edge. At larger offsets the vertices are
// rounded to float first and the target is the edge point of the rounded vertices, rounded to
// float: within half an ULP of the edge, in the interior of the quad, which the ray is checked to
// cross (as seen along the ray, the quad's two far vertices lie on opposite sides of the edge,
// each triangle at least 0.01 off edge-on), so a ray that hits neither triangle is a leak. Fan rays
// aim exactly at the apex (a float at every offset; d = V − o is exact and checked), from
// directions that see every triangle of the fan from the same side, at least 0.01 off edge-on:
// the fan then covers the apex as seen along the ray, and a ray that hits none of its triangles is
// a leak. Vertex orders rotate from one configuration to the next (and the quad's second triangle
// flips winding) so that every edge function takes its turn at the shared edge.
#include "accuracy_geometry.h"

#include <algorithm>
#include <array>
#include <cmath>

#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <glm/vector_relational.hpp>

namespace accuracy {

dvec3 widen(const vec3& v) { return dvec3(v); }

void widenL(const vec3& v, long double out[3]) {
  out[0] = v.x;
  out[1] = v.y;
  out[2] = v.z;
}

void Batch::addRays(const std::vector<RayF>& cellRays, int cell) {
  for (const RayF& r : cellRays) {
    rays.push_back(r);
    rayConfig.push_back(uint32_t(cell));
  }
}

void Batch::finish() {
  vertsD.resize(verts.size());
  for (size_t i = 0; i < verts.size(); ++i) vertsD[i] = widen(verts[i]);
  raysO.resize(rays.size());
  raysD.resize(rays.size());
  for (size_t i = 0; i < rays.size(); ++i) {
    raysO[i] = widen(rays[i].o);
    raysD[i] = widen(rays[i].d);
  }
}

void Batch::countNotExact() {
  // In double, where a float sum is exact: o + d must be the target.
  notExact = 0;
  for (size_t i = 0; i < rays.size(); ++i) {
    const vec3 target = rays[i].o + rays[i].d;
    if (raysO[i] + raysD[i] != widen(target)) ++notExact;
  }
}

namespace {

constexpr double kGrid = 1.0 / 2048.0;  // local coordinates: multiples of 2^-11
constexpr double kCellSide = 4.0;

double onGrid(std::mt19937_64& rng, double half) {
  std::uniform_int_distribution<int> k(-int(half / kGrid), int(half / kGrid));
  return k(rng) * kGrid;
}

dvec3 gridPoint(std::mt19937_64& rng, double half) {
  return {onGrid(rng, half), onGrid(rng, half), onGrid(rng, half)};
}
dvec3 snap(const dvec3& p) { return glm::round(p / kGrid) * kGrid; }

dvec3 cellCentre(int cell) {
  const int i = cell % kLatticeSide, j = (cell / kLatticeSide) % kLatticeSide,
            k = cell / (kLatticeSide * kLatticeSide);
  const auto c = [](int n) { return kCellSide * (n - 0.5 * (kLatticeSide - 1)); };
  return {c(i), c(j), c(k)};
}

vec3 toFloat(const dvec3& local, const dvec3& base) { return vec3(local + base); }

// Seen along dir, is each triangle of the list front-facing with the same sign, and at least
// `margin` off edge-on? Triangles are given by their float vertices.
bool sameSideClear(const dvec3& dir, const std::vector<std::array<dvec3, 3>>& tris, double margin) {
  int sign = 0;
  for (const auto& t : tris) {
    const dvec3 n = glm::cross(t[1] - t[0], t[2] - t[0]);
    const double len = glm::length(n);
    if (!(len > 0.0)) return false;
    const double s = glm::dot(dir, n / len);
    if (!(std::abs(s) >= margin)) return false;
    const int sg = s > 0 ? 1 : -1;
    if (sign == 0) sign = sg;
    if (sg != sign) return false;
  }
  return true;
}

// (X − o) × (Y − o) · d in long double. Every quantity here is a float, the differences of
// nearby floats are floats on the same grid, and within the lattice's magnitudes the products and
// their sums need at most about 60 significant bits: the 64-bit significand holds them exactly.
long double volume(const vec3& x, const vec3& y, const vec3& o, const vec3& d) {
  long double X[3], Y[3], O[3], D[3];
  widenL(x, X);
  widenL(y, Y);
  widenL(o, O);
  widenL(d, D);
  for (int i = 0; i < 3; ++i) X[i] -= O[i], Y[i] -= O[i];
  return (X[1] * Y[2] - X[2] * Y[1]) * D[0] + (X[2] * Y[0] - X[0] * Y[2]) * D[1] +
         (X[0] * Y[1] - X[1] * Y[0]) * D[2];
}

// Does the ray o + t·d cross triangle (a, b, c) strictly inside its edges a–b and b–c, and on
// or inside c–a (the shared edge)? Exact (see volume), but for the sign of t. The coarse float
// grid at large offsets puts some rays exactly through a quad's outer edge or corner, where a
// hit is a matter of convention: those are excluded.
bool trulyHits(const vec3& a, const vec3& b, const vec3& c, const vec3& o, const vec3& d) {
  const long double s1 = volume(a, b, o, d), s2 = volume(b, c, o, d), s3 = volume(c, a, o, d);
  const bool pos = s1 > 0 && s2 > 0 && s3 >= 0, neg = s1 < 0 && s2 < 0 && s3 <= 0;
  if (!(pos || neg)) return false;
  // Ahead of the origin: the plane's crossing t = n·(a − o) / n·d is positive (far from 0 here).
  long double A[3], B[3], C[3], O[3], D[3];
  widenL(a, A);
  widenL(b, B);
  widenL(c, C);
  widenL(o, O);
  widenL(d, D);
  long double e1[3], e2[3], ao[3];
  for (int i = 0; i < 3; ++i) e1[i] = B[i] - A[i], e2[i] = C[i] - A[i], ao[i] = A[i] - O[i];
  const long double n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
                            e1[0] * e2[1] - e1[1] * e2[0]};
  const long double num = n[0] * ao[0] + n[1] * ao[1] + n[2] * ao[2],
                    den = n[0] * D[0] + n[1] * D[1] + n[2] * D[2];
  return num / den > 0.01L;
}

// Pushes triangle (p0, p1, p2) with its vertex order rotated by `rot` and, when `flip`, reversed.
void pushTriangle(Batch& b, const vec3& p0, const vec3& p1, const vec3& p2, int rot, bool flip) {
  const vec3 t[3] = {p0, p1, p2};
  const vec3 &a = t[rot % 3], &bb = t[(rot + (flip ? 2 : 1)) % 3],
             &c = t[(rot + (flip ? 1 : 2)) % 3];
  b.verts.push_back(a);
  b.verts.push_back(bb);
  b.verts.push_back(c);
}

}  // namespace

// Quads of two triangles, (A, B, C) and (A, C, D), sharing the edge A–C; raysPerConfig rays each,
// aimed at points on the shared edge (see the comment at the top).
Batch makeEdgeBatch(std::mt19937_64& rng, double offset, int raysPerConfig) {
  Batch batch;
  batch.offset = offset;
  batch.trisPerConfig = 2;
  const dvec3 off(offset);
  std::uniform_int_distribution<int> edgeK(26, 230);  // s = k/256 in [0.1, 0.9]
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int cell = 0; cell < kCells; ++cell) {
    const dvec3 base = cellCentre(cell) + off;
    for (;;) {
      const dvec3 a = gridPoint(rng, 0.5), c = gridPoint(rng, 0.5), e = c - a;
      if (glm::length(e) < 0.25) continue;
      const dvec3 w = gridPoint(rng, 0.25);
      if (glm::length(glm::cross(e, w)) < 0.0625 * glm::length(e)) continue;
      const dvec3 b = snap(a + (0.2 + 0.6 * unit(rng)) * e + w + gridPoint(rng, 1.0 / 32));
      const dvec3 d2 = snap(a + (0.2 + 0.6 * unit(rng)) * e - w + gridPoint(rng, 1.0 / 32));
      if (glm::any(glm::greaterThan(glm::abs(b), dvec3(0.75))) ||
          glm::any(glm::greaterThan(glm::abs(d2), dvec3(0.75))))
        continue;
      const vec3 af = toFloat(a, base), bf = toFloat(b, base), cf = toFloat(c, base),
                 df2 = toFloat(d2, base);
      const dvec3 A = widen(af), B = widen(bf), C = widen(cf), D = widen(df2), E = C - A;
      if (!(glm::dot(glm::cross(E, B - A), glm::cross(E, D - A)) < 0.0)) continue;
      // The rays: each must see B and D on opposite sides of the edge, clear of edge-on.
      std::vector<RayF> rays;
      int tries = 0;
      while (int(rays.size()) < raysPerConfig && tries < 200 * raysPerConfig) {
        ++tries;
        const double s = edgeK(rng) / 256.0;
        const vec3 pf = vec3(A + s * E);  // exact at offset 0, else within half an ULP of the edge
        const dvec3 ol = gridPoint(rng, 1.75);
        const vec3 of = toFloat(ol, base);
        const dvec3 P = widen(pf), O = widen(of);
        if (glm::length(P - O) < 0.25) continue;
        const dvec3 dir = glm::normalize(P - O);
        const double sideB = glm::dot(dir, glm::normalize(glm::cross(E, B - A)));
        const double sideD = glm::dot(dir, glm::normalize(glm::cross(E, D - A)));
        if (!(sideB * sideD < 0.0) || std::min(std::abs(sideB), std::abs(sideD)) < 0.01) continue;
        const vec3 df = pf - of;
        // The rounded target may leave the quad as seen along the ray: keep only rays that truly
        // cross it, decided exactly.
        if (!trulyHits(af, bf, cf, of, df) && !trulyHits(cf, df2, af, of, df)) continue;
        rays.push_back({of, df});
      }
      if (int(rays.size()) < raysPerConfig) continue;
      const int rot1 = cell % 3, rot2 = (cell / 3) % 3;
      const bool flip = (cell / 9) % 2 == 1;
      pushTriangle(batch, af, bf, cf, rot1, false);
      pushTriangle(batch, af, cf, df2, rot2, flip);
      batch.addRays(rays, cell);
      break;
    }
  }
  batch.finish();
  batch.countNotExact();
  return batch;
}

// Closed fans of n triangles (V, R_i, R_i+1) around an apex V, like a cone's tip; rays aimed
// exactly at V from directions that see every triangle from the same side.
Batch makeFanBatch(std::mt19937_64& rng, double offset, int n, int raysPerConfig) {
  Batch batch;
  batch.offset = offset;
  batch.trisPerConfig = n;
  const dvec3 off(offset);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> normal(0.0, 1.0);
  constexpr double kPi = 3.141592653589793;
  for (int cell = 0; cell < kCells; ++cell) {
    const dvec3 base = cellCentre(cell) + off;
    for (;;) {
      const dvec3 v = gridPoint(rng, 0.125);
      dvec3 axis(normal(rng), normal(rng), normal(rng));
      if (glm::length(axis) < 0.1) continue;
      axis = glm::normalize(axis);
      const dvec3 helper = std::abs(axis.x) < 0.9 ? dvec3(1, 0, 0) : dvec3(0, 1, 0);
      const dvec3 u = glm::normalize(glm::cross(axis, helper)), w = glm::cross(axis, u);
      const double radius = 0.25 + 0.15 * unit(rng), height = 0.08 + 0.2 * unit(rng);
      std::vector<dvec3> ring(static_cast<size_t>(n));
      for (int i = 0; i < n; ++i) {
        const double theta = 2.0 * kPi * (i + 0.3 * (unit(rng) - 0.5)) / n;
        const double rr = radius * (0.85 + 0.3 * unit(rng));
        ring[size_t(i)] =
            snap(v - height * axis + rr * (std::cos(theta) * u + std::sin(theta) * w));
      }
      const vec3 vf = toFloat(v, base);
      std::vector<vec3> ringF(static_cast<size_t>(n));
      for (int i = 0; i < n; ++i) ringF[size_t(i)] = toFloat(ring[size_t(i)], base);
      const dvec3 V = widen(vf);
      std::vector<std::array<dvec3, 3>> tris;
      for (int i = 0; i < n; ++i)
        tris.push_back({V, widen(ringF[size_t(i)]), widen(ringF[size_t((i + 1) % n)])});
      std::vector<RayF> rays;
      int tries = 0;
      while (int(rays.size()) < raysPerConfig && tries < 100 * raysPerConfig) {
        ++tries;
        const vec3 of = toFloat(gridPoint(rng, 1.75), base);
        const dvec3 O = widen(of);
        if (glm::length(V - O) < 0.25) continue;
        if (!sameSideClear(glm::normalize(V - O), tris, 0.01)) continue;
        rays.push_back({of, vf - of});
      }
      if (int(rays.size()) < raysPerConfig) continue;
      for (int i = 0; i < n; ++i)
        pushTriangle(batch, vf, ringF[size_t(i)], ringF[size_t((i + 1) % n)], (cell + i) % 3,
                     false);
      batch.addRays(rays, cell);
      break;
    }
  }
  batch.finish();
  batch.countNotExact();
  return batch;
}

// One well-shaped triangle per cell (every angle ≥ 20°) and rays at least 30° off its plane aimed
// at interior points whose barycentrics are all ≥ 0.01: ordinary hits.
Batch makeInteriorBatch(std::mt19937_64& rng, int raysPerConfig) {
  Batch batch;
  batch.trisPerConfig = 1;
  std::uniform_real_distribution<double> unit(0.0, 1.0), sym(-1.0, 1.0);
  const auto angle = [](const dvec3& p, const dvec3& q, const dvec3& r) {
    return std::acos(std::clamp(glm::dot(glm::normalize(q - p), glm::normalize(r - p)), -1.0, 1.0));
  };
  for (int cell = 0; cell < kCells; ++cell) {
    const dvec3 base = cellCentre(cell);
    for (;;) {
      const dvec3 a(0.5 * sym(rng), 0.5 * sym(rng), 0.5 * sym(rng)),
          b(0.5 * sym(rng), 0.5 * sym(rng), 0.5 * sym(rng)),
          c(0.5 * sym(rng), 0.5 * sym(rng), 0.5 * sym(rng));
      const double minAngle =
          std::min({angle(a, b, c), angle(b, c, a), angle(c, a, b)}) * 180.0 / 3.141592653589793;
      if (!(minAngle >= 20.0) || glm::length(b - a) < 0.2) continue;
      const vec3 af = toFloat(a, base), bf = toFloat(b, base), cf = toFloat(c, base);
      const dvec3 A = widen(af), B = widen(bf), C = widen(cf);
      const dvec3 n = glm::normalize(glm::cross(B - A, C - A));
      std::vector<RayF> rays;
      while (int(rays.size()) < raysPerConfig) {
        double beta = unit(rng), gamma = unit(rng);
        if (beta + gamma > 1.0) beta = 1.0 - beta, gamma = 1.0 - gamma;
        const double alpha = 1.0 - beta - gamma;
        if (std::min({alpha, beta, gamma}) < 0.01) continue;
        const dvec3 target = alpha * A + beta * B + gamma * C;
        const dvec3 wdir(sym(rng), sym(rng), sym(rng));
        if (glm::length(wdir) < 0.1) continue;
        const dvec3 dir = glm::normalize(wdir);
        if (std::abs(glm::dot(dir, n)) < 0.5) continue;
        const double distance = 0.25 + 1.0 * unit(rng);
        const dvec3 o = target - distance * dir;
        if (glm::any(glm::greaterThan(glm::abs(o - base), dvec3(1.9)))) continue;
        const double speed = 0.5 + 1.5 * unit(rng);
        rays.push_back({vec3(o), vec3(speed * dir)});
      }
      batch.verts.push_back(af);
      batch.verts.push_back(bf);
      batch.verts.push_back(cf);
      batch.addRays(rays, cell);
      break;
    }
  }
  batch.finish();
  return batch;
}

// The scene Embree sees for a batch: one mesh of all its triangles, nothing shared by index.
rt::Scene sceneOf(const Batch& b) {
  rt::Scene scene;
  scene.name = "accuracy";
  scene.materials.push_back(rt::Material{});
  scene.materialNames.push_back("default");
  rt::TriangleMesh mesh;
  mesh.name = "configurations";
  mesh.positions.reserve(b.verts.size());
  for (const vec3& v : b.verts) mesh.positions.push_back(v);
  for (size_t i = 0; i < b.verts.size() / 3; ++i)
    mesh.triangles.emplace_back(uint32_t(3 * i), uint32_t(3 * i + 1), uint32_t(3 * i + 2));
  scene.meshes.push_back(std::move(mesh));
  return scene;
}

}  // namespace accuracy
