// The timed configurations of rt_overhead_bench: every bare Embree and rt query on the recorded
// rays. One set per thread count.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <embree3/rtcore.h>

#include "embree_intersector.h"
#include "overhead.h"
#include "overhead_bare.h"
#include "overhead_ceiling.h"
#include "overhead_record.h"

namespace overhead {

struct Config {
  // camera, shadow, shadow-camera, shadow-secondary, reflection, refraction, all
  std::string kind;
  std::string side;   // bare, rt
  std::string query;  // what is called
  int threads = 1;
  size_t rays = 0;    // per pass
  size_t chunks = 0;  // parallel_for items per pass (0: `whole` runs the pass)
  std::function<void(size_t)> chunk;
  std::function<size_t()> whole;  // one pass; returns the rays it traced
  int passes = 1;
  std::vector<double> mrays;     // per wall second
  std::vector<double> cpuMrays;  // per second of the process's CPU time (all its threads)
  std::string label() const {
    return side + " " + kind + " " + query + " " + std::to_string(threads) + "t";
  }
};

// What the configurations trace: rt's intersector with packets on and off, rt's own RTCScene, and
// the bare copies of its geometry.
struct Subjects {
  const rt::Scene& scene;
  const rt::EmbreeIntersector& rtOn;
  const rt::EmbreeIntersector& rtOff;
  RTCScene native;
  const BareScene& bare;
  const BareScene& bareOpaque;
  const Ceiling& ceiling;
};

// Per-ray results of one thread count's configurations, written by every timed pass; compared
// after the warm-up.
struct Answers {
  std::vector<BareHit> bareCam1, bareCam16, bareCamCopy, bareRefl, bareRefr;
  std::vector<uint8_t> bareSh1, bareShCam1, bareShCam16, bareShDense, bareShSec, bareShOpaque,
      bareShCamOpaque;
  std::vector<rt::Hit> rtCam, rtCamOff, rtCamOn, rtRefl, rtRefr;
  std::vector<rt::Color> rtSh, rtShCamOn, rtShCamOff;
  CeilingAnswers ceiling;  // the replay of the whole render's calls
};

// Every configuration at every thread count of opt.threads, a kind's bare and rt runs next to each
// other, only those whose label contains opt.only when it is set. `answers` gets one Answers per
// thread count, which the configurations write into.
std::vector<Config> makeConfigs(const Options& opt, const Subjects& subjects,
                                const RecordedRays& rays,
                                std::vector<std::unique_ptr<Answers>>& answers);

// One pass each, which sets the passes per run so that a run lasts at least minSeconds.
void warmUp(std::vector<Config>& configs, double minSeconds);

// `reps` interleaved repetitions of every configuration, the rates of each kept.
void timeRepetitions(std::vector<Config>& configs, int reps);

// The answers of one thread count compared: bare against bare, rt against bare.
std::vector<std::string> checkAnswers(const Answers& r, const RecordedRays& rays);

}  // namespace overhead
