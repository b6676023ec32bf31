#include "render_stats.h"

#include "shape_kinds.h"

#include <cstdio>

#include <nlohmann/json.hpp>

namespace rt {

void RenderStats::describe(const Scene& scene, const RenderResult& result) {
  width = scene.image.width;
  height = scene.image.height;
  rays = result.rays;
  renderSeconds = result.seconds;
  atFirstTile = result.firstTileSinceStart;
  firstTileUnix = result.firstTileUnix;
  analyticShapes.clear();
  forEachAnalyticShape([&]<class Shape>(std::type_identity<Shape>) {
    analyticShapes.emplace_back(ShapeTraits<Shape>::plural, shapesOf<Shape>(scene).size());
  });
  planes = scene.planes.size();
  meshes = scene.meshes.size();
  triangles = scene.triangleCount();
  instances = scene.instances.size();
  storedTriangles = scene.storedTriangleCount();
  lights = scene.lights.size();
}

void RenderStats::describe(const IntersectorStats& backendStats) {
  backend = backendStats.backend;
  accelerationBytes = backendStats.accelerationBytes;
  primitiveTests = backendStats.primitiveTests;
}

std::string RenderStats::line() const {
  char buffer[512];
  std::snprintf(buffer, sizeof buffer,
                "%dx%d | rays: %llu camera, %llu shadow, %llu reflection, %llu refraction | cut: "
                "%llu by depth, "
                "%llu by weight, %llu by budget | %.3f s | %.2f Mrays/s",
                width, height, (unsigned long long)rays.camera, (unsigned long long)rays.shadow,
                (unsigned long long)rays.reflection, (unsigned long long)rays.refraction,
                (unsigned long long)rays.cutByDepth, (unsigned long long)rays.cutByWeight,
                (unsigned long long)rays.cutByBudget, renderSeconds, mraysPerSecond());
  std::string text = buffer;
  if (backend == "naive") text += " | " + std::to_string(primitiveTests) + " ray-primitive tests";
  if (!ranks.empty()) {
    uint64_t sent = 0;
    std::string tiles;
    for (const RankFigures& r : ranks) {
      sent += r.bytesSent;
      tiles += (tiles.empty() ? "" : "/") + std::to_string(r.tiles);
    }
    std::snprintf(buffer, sizeof buffer, " | %zu rank%s: tiles %s, %.2f MB sent", ranks.size(),
                  ranks.size() == 1 ? "" : "s", tiles.c_str(), double(sent) * 1e-6);
    text += buffer;
  }
  return text;
}

std::string RenderStats::json() const {
  nlohmann::ordered_json primitives;
  for (const auto& [plural, count] : analyticShapes) primitives[plural] = count;
  primitives.update({{"planes", planes},
                     {"meshes", meshes},
                     {"triangles", triangles},
                     {"instances", instances},
                     {"stored_triangles", storedTriangles}});
  nlohmann::ordered_json j = {
      {"width", width},
      {"height", height},
      {"rays",
       {{"camera", rays.camera},
        {"shadow", rays.shadow},
        {"reflection", rays.reflection},
        {"refraction", rays.refraction},
        {"total", rays.traced()}}},
      {"cut",
       {{"max_depth", rays.cutByDepth},
        {"min_weight", rays.cutByWeight},
        {"ray_budget", rays.cutByBudget}}},
      {"primitives", primitives},
      {"memory", {{"acceleration_bytes", accelerationBytes}, {"peak_rss_bytes", peakRssBytes}}},
      {"lights", lights},
      {"backend", backend},
      {"primitive_tests", primitiveTests},
      {"seconds", {{"load", loadSeconds}, {"bvh_build", buildSeconds}, {"render", renderSeconds}}},
      {"mrays_per_second", mraysPerSecond()},
      {"startup",
       {{"command", atCommand},
        {"scene_loaded", atLoaded},
        {"bvh_built", atBuilt},
        {"first_tile", atFirstTile},
        {"images_written", atWritten},
        {"first_tile_unix", firstTileUnix}}},
  };
  if (!ranks.empty()) {
    nlohmann::ordered_json list = nlohmann::ordered_json::array();
    for (const RankFigures& r : ranks)
      list.push_back({{"rank", r.rank},
                      {"tiles", r.tiles},
                      {"rays", r.rays.traced()},
                      {"busy_seconds", r.busySeconds},
                      {"bytes_sent", r.bytesSent}});
    j["ranks"] = list;
  }
  return j.dump(2) + "\n";
}

}  // namespace rt
