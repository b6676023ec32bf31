// The backend a render traces with, chosen by name: Embree's BVH or the naive reference.
#pragma once

#include <memory>

#include "embree_intersector.h"
#include "naive_intersector.h"

namespace rt {

enum class Backend { Embree, Naive };
inline constexpr EnumName<Backend> kBackendNames[] = {{"embree", Backend::Embree},
                                                      {"naive", Backend::Naive}};

// Everything that configures a backend. `forms` applies to both; each backend reads only its own
// options (the command line refuses the other's).
struct BackendOptions {
  Backend backend = Backend::Embree;
  QuadraticForms forms;
  EmbreeOptions embree;
  NaiveOptions naive;
};

// The chosen backend over `scene`, which must outlive it. Throws what its constructor throws.
std::unique_ptr<Intersector> makeIntersector(const Scene& scene, const BackendOptions& options);

}  // namespace rt
