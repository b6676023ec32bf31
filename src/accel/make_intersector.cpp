#include "make_intersector.h"

namespace rt {

std::unique_ptr<Intersector> makeIntersector(const Scene& scene, const BackendOptions& options) {
  switch (options.backend) {
    case Backend::Embree:
      return std::make_unique<EmbreeIntersector>(scene, options.embree, options.forms);
    case Backend::Naive:
      return std::make_unique<NaiveIntersector>(scene, options.naive, options.forms);
  }
  return nullptr;  // not reached: the switch names every backend
}

}  // namespace rt
