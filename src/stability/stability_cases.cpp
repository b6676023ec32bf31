#include "stability_case.h"

namespace rt::stability {

// Defined in the case files.
std::vector<Result> runSharedEdges(const Options&);            // S1
std::vector<Result> runSharedVertices(const Options&);         // S2
std::vector<Result> runClosedMeshParity(const Options&);       // S3
std::vector<Result> runFarSpheres(const Options&);             // S5
std::vector<Result> runFarCylinders(const Options&);           // S6
std::vector<Result> runGrazingRays(const Options&);            // S7
std::vector<Result> runFresnelAndTir(const Options&);          // S9
std::vector<Result> runTranslationInvariance(const Options&);  // S4
std::vector<Result> runScaleInvariance(const Options&);        // S12
std::vector<Result> runDegenerateInput(const Options&);        // S8
std::vector<Result> runAnalyticRadiance(const Options&);       // S10
std::vector<Result> runBackendAgreement(const Options&);       // S11
std::vector<Result> runClosedSurfaceExits(const Options&);     // S13

const std::vector<Case>& allCases() {
  static const std::vector<Case> cases = {
      {"S1", "shared-edge cracks", runSharedEdges},
      {"S2", "shared-vertex fans", runSharedVertices},
      {"S3", "closed-mesh parity", runClosedMeshParity},
      {"S4", "translation invariance and self-hits", runTranslationInvariance},
      {"S5", "far and small spheres", runFarSpheres},
      {"S6", "far and thin cylinders", runFarCylinders},
      {"S7", "grazing rays and needles", runGrazingRays},
      {"S8", "degenerate input", runDegenerateInput},
      {"S9", "Fresnel and total internal reflection", runFresnelAndTir},
      {"S10", "analytic radiance", runAnalyticRadiance},
      {"S11", "backend agreement", runBackendAgreement},
      {"S12", "scale invariance", runScaleInvariance},
      {"S13", "closed surfaces left nearly tangentially", runClosedSurfaceExits},
  };
  return cases;
}

}  // namespace rt::stability
