#include "stability_command.h"

#include <cstdio>
#include <vector>

#include "stability_report.h"

namespace rt {

int runStability(const StabilityCommand& command) {
  stability::Options options;
  options.quick = command.quick;
  std::vector<std::string> only;
  for (size_t at = 0; !command.cases.empty() && at <= command.cases.size();) {
    const size_t end = std::min(command.cases.find(',', at), command.cases.size());
    only.push_back(command.cases.substr(at, end - at));
    at = end + 1;
  }
  const auto results = stability::runSuite(options, only);
  const std::filesystem::path csv = command.out / "stability.csv";
  stability::writeCsv(csv, results);
  std::printf("%swrote %s (%zu rows)\n", stability::summary(results).c_str(), csv.c_str(),
              results.size());
  return 0;
}

}  // namespace rt
