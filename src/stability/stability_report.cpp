#include "stability_report.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <stdexcept>

#include "input_error.h"

namespace rt::stability {

std::vector<Result> runSuite(const Options& options, const std::vector<std::string>& only) {
  for (const std::string& id : only) {
    const auto& cases = allCases();
    if (std::none_of(cases.begin(), cases.end(), [&](const Case& c) { return id == c.id; }))
      throw InputError("--case: no case " + id);
  }
  std::vector<Result> all;
  for (const Case& c : allCases()) {
    if (!only.empty() && std::find(only.begin(), only.end(), std::string(c.id)) == only.end())
      continue;
    const auto start = std::chrono::steady_clock::now();
    std::vector<Result> results = c.run(options);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    uint64_t failures = 0, trials = 0;
    for (const Result& r : results) {
      if (r.trials == 0)
        throw std::runtime_error(std::string(c.id) + " " + r.method + " " + r.parameter +
                                 ": no trials");
      failures += r.failures, trials += r.trials;
    }
    if (results.empty())
      throw std::runtime_error(std::string(c.id) + ": the case reported nothing");
    std::fprintf(stderr, "%s %s: %zu rows, %llu failures in %llu trials, %.1f s\n", c.id, c.title,
                 results.size(), (unsigned long long)failures, (unsigned long long)trials, seconds);
    all.insert(all.end(), results.begin(), results.end());
  }
  return all;
}

namespace {
std::string csvField(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}
}  // namespace

void writeCsv(const std::filesystem::path& file, const std::vector<Result>& results) {
  if (file.has_parent_path()) std::filesystem::create_directories(file.parent_path());
  const std::filesystem::path temporary = file.string() + ".tmp";
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    out << "case,method,parameter,failures,trials,rate,wilson_lower,wilson_upper,worst_error,"
           "note\n";
    char number[160];
    for (const Result& r : results) {
      const Interval w = wilson(r.failures, r.trials);
      const double rate = r.trials ? double(r.failures) / double(r.trials) : 0.0;
      std::snprintf(number, sizeof number, "%llu,%llu,%.6g,%.6g,%.6g,%.6g",
                    (unsigned long long)r.failures, (unsigned long long)r.trials, rate, w.lower,
                    w.upper, r.worstError);
      out << csvField(r.caseId) << ',' << csvField(r.method) << ',' << csvField(r.parameter) << ','
          << number << ',' << csvField(r.note) << '\n';
    }
    out.flush();
    if (!out) throw std::runtime_error("cannot write " + temporary.string());
  }
  std::filesystem::rename(temporary, file);
}

std::string summary(const std::vector<Result>& results) {
  std::vector<const Result*> sorted;
  for (const Result& r : results) sorted.push_back(&r);
  std::stable_sort(sorted.begin(), sorted.end(), [](const Result* a, const Result* b) {
    return (a->failures > 0) > (b->failures > 0);
  });
  std::string text;
  char line[512];
  for (const Result* r : sorted) {
    const Interval w = wilson(r->failures, r->trials);
    std::snprintf(
        line, sizeof line, "%s %s %s: %llu of %llu (95%%: %.2g – %.2g), worst error %.3g\n",
        r->caseId.c_str(), r->method.c_str(), r->parameter.c_str(), (unsigned long long)r->failures,
        (unsigned long long)r->trials, w.lower, w.upper, r->worstError);
    text += line;
  }
  return text;
}

}  // namespace rt::stability
