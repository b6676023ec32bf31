// The distributed render's protocol (app/distributed_render.h) over threads of this process: the
// ranks' feeds, settlement and figures, without MPI. N "ranks" each load the scene and build
// their own BVH, as under mpirun; rank 0's image, AOVs and ray counts must equal a one-process
// render's, bit for bit, for every tile order the sharing gives. The processes and faults under
// mpirun itself are tests/mpi_render_test.py.
#include <condition_variable>
#include <cstring>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "communicator.h"
#include "distributed_render.h"
#include "make_intersector.h"
#include "renderer.h"
#include "scene_loader.h"

namespace {

using rt::Communicator;
using rt::Message;

// Every rank's mailbox, one per rank, shared by the ranks' communicators.
struct Post {
  explicit Post(int ranks) : boxes(size_t(ranks)) {}
  struct Box {
    std::mutex mutex;
    std::condition_variable arrived;
    std::deque<Message> messages;
  };
  std::vector<Box> boxes;
};

class ThreadCommunicator : public Communicator {
 public:
  ThreadCommunicator(Post& post, int rank) : post_(post), rank_(rank) {}
  int rank() const override { return rank_; }
  int size() const override { return int(post_.boxes.size()); }
  void send(int to, int tag, const std::vector<unsigned char>& bytes) override {
    Post::Box& box = post_.boxes[size_t(to)];
    {
      std::lock_guard lock(box.mutex);
      box.messages.push_back({rank_, tag, bytes});
    }
    box.arrived.notify_all();
    sent_ += bytes.size();
  }
  Message receive(int from) override {
    Post::Box& box = post_.boxes[size_t(rank_)];
    std::unique_lock lock(box.mutex);
    for (;;) {
      for (auto it = box.messages.begin(); it != box.messages.end(); ++it)
        if (from == kAnyRank || it->from == from) {
          Message m = std::move(*it);
          box.messages.erase(it);
          return m;
        }
      box.arrived.wait(lock);
    }
  }
  std::optional<Message> poll() override {
    Post::Box& box = post_.boxes[size_t(rank_)];
    std::lock_guard lock(box.mutex);
    if (box.messages.empty()) return std::nullopt;
    Message m = std::move(box.messages.front());
    box.messages.pop_front();
    return m;
  }
  uint64_t bytesSent() const override { return sent_; }
  [[noreturn]] void abort(int) override { std::abort(); }

 private:
  Post& post_;
  int rank_;
  uint64_t sent_ = 0;
};

rt::Scene loadWhitted(int width, int height, rt::Antialiasing aa, int spp) {
  std::vector<std::string> warnings;
  rt::Scene s = rt::loadScene(std::string(RT_SOURCE_DIR) + "/scenes/whitted.json", warnings);
  s.image.width = width;
  s.image.height = height;
  s.image.aa = aa;
  s.image.spp = spp;
  return s;
}

struct Outcome {
  rt::RenderResult result;
  std::vector<rt::RankFigures> figures;
  std::vector<int> statuses;
};

// `ranks` ranks rendering `scene`'s copies with `options`; rank 0's result and every status.
Outcome renderShared(int ranks, const std::function<rt::Scene()>& scene,
                     const rt::RenderOptions& options, std::vector<int> failing = {}) {
  Post post(ranks);
  Outcome out;
  out.statuses.assign(size_t(ranks), -1);
  std::vector<std::thread> threads;
  for (int r = 0; r < ranks; ++r)
    threads.emplace_back([&, r] {
      ThreadCommunicator comm(post, r);
      const rt::Scene s = scene();
      const auto intersector = rt::makeIntersector(s, {});
      const bool fails = std::find(failing.begin(), failing.end(), r) != failing.end();
      const rt::Settlement settled =
          rt::settle(comm, fails ? 2 : 0, {fails ? "no such file" : ""}, 1 + r % 2);
      out.statuses[size_t(r)] = settled.status;
      if (settled.status != 0) return;
      const int w = s.image.width, h = s.image.height;
      const rt::PixelWindow window = options.crop.value_or(rt::PixelWindow{0, 0, w, h});
      rt::RenderOptions o = options;
      if (r == 0) {
        rt::CoordinatorFeed feed(comm, w, h, window, 1, settled.workerThreads);
        o.feed = &feed;
        out.result = rt::render(s, *intersector, o);
        out.figures = feed.figures();
      } else {
        rt::WorkerFeed feed(comm, w, h, window,
                            [&] { return intersector->stats().primitiveTests; });
        o.feed = &feed;
        rt::render(s, *intersector, o);
      }
    });
  for (auto& t : threads) t.join();
  return out;
}

void expectSameRender(const rt::RenderResult& a, const rt::RenderResult& b) {
  ASSERT_EQ(a.image.width, b.image.width);
  ASSERT_EQ(a.image.height, b.image.height);
  EXPECT_EQ(std::memcmp(a.image.pixels.data(), b.image.pixels.data(),
                        a.image.pixels.size() * sizeof(rt::Color)),
            0);
  EXPECT_EQ(a.rays.camera, b.rays.camera);
  EXPECT_EQ(a.rays.shadow, b.rays.shadow);
  EXPECT_EQ(a.rays.reflection, b.rays.reflection);
  EXPECT_EQ(a.rays.refraction, b.rays.refraction);
  EXPECT_EQ(a.rays.cutByWeight, b.rays.cutByWeight);
  ASSERT_EQ(a.aovs.pixels.size(), b.aovs.pixels.size());
  if (a.aovs.pixels.empty()) return;  // memcmp may not take the null data() of an empty vector
  EXPECT_EQ(std::memcmp(a.aovs.pixels.data(), b.aovs.pixels.data(),
                        a.aovs.pixels.size() * sizeof(rt::PixelAov)),
            0);
}

struct Case {
  const char* name;
  int ranks;
  rt::Antialiasing aa;
  int spp;
  bool aovs;
  std::optional<rt::PixelWindow> crop;
};

class SharedRender : public ::testing::TestWithParam<Case> {};

TEST_P(SharedRender, MatchesOneProcessBitForBit) {
  const Case& c = GetParam();
  const auto scene = [&] { return loadWhitted(100, 75, c.aa, c.spp); };
  rt::RenderOptions options;
  options.crop = c.crop;
  if (c.aovs) options.aovs = rt::AovSelection{true, true, true, true};
  const rt::Scene s = scene();
  const auto intersector = rt::makeIntersector(s, {});
  const rt::RenderResult alone = rt::render(s, *intersector, options);
  const Outcome shared = renderShared(c.ranks, scene, options);
  for (int status : shared.statuses) EXPECT_EQ(status, 0);
  expectSameRender(alone, shared.result);
  // every rank accounted for, the tiles inside the window each traced once
  ASSERT_EQ(shared.figures.size(), size_t(c.ranks));
  uint64_t tiles = 0, rays = 0;
  for (const rt::RankFigures& f : shared.figures) tiles += f.tiles, rays += f.rays.traced();
  size_t inside = 0;
  const rt::PixelWindow window = c.crop.value_or(rt::PixelWindow{0, 0, 100, 75});
  for (size_t i = 0; i < rt::tileCount(100, 75); ++i) {
    const rt::PixelWindow t = rt::tileWindow(i, 100, 75, window);
    inside += t.x0 < t.x1 && t.y0 < t.y1;
  }
  EXPECT_EQ(tiles, inside);
  EXPECT_EQ(rays, alone.rays.traced());
  if (c.ranks > 1) {
    EXPECT_GT(shared.figures[1].bytesSent, 0u);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Modes, SharedRender,
    ::testing::Values(Case{"one_rank", 1, rt::Antialiasing::Stratified, 1, false, {}},
                      Case{"three_ranks", 3, rt::Antialiasing::Stratified, 1, false, {}},
                      Case{"five_ranks_spp4", 5, rt::Antialiasing::Stratified, 4, false, {}},
                      Case{"three_ranks_adaptive", 3, rt::Antialiasing::Adaptive, 1, false, {}},
                      Case{"three_ranks_aovs", 3, rt::Antialiasing::Stratified, 1, true, {}},
                      Case{"three_ranks_crop", 3, rt::Antialiasing::Stratified, 1, false,
                           rt::PixelWindow{7, 9, 61, 40}}),
    [](const auto& info) { return std::string(info.param.name); });

TEST(Settlement, AFailedWorkerStopsEveryRankWithItsStatus) {
  rt::RenderOptions options;
  const auto scene = [] { return loadWhitted(32, 24, rt::Antialiasing::Stratified, 1); };
  testing::internal::CaptureStderr();
  const Outcome out = renderShared(3, scene, options, {2});
  const std::string printed = testing::internal::GetCapturedStderr();
  for (int status : out.statuses) EXPECT_EQ(status, 2);
  EXPECT_EQ(printed, "rt: rank 2: no such file\n");  // once, by rank 0, naming the worker
}

TEST(Settlement, WhenRankZeroFailsOnlyItsMessageIsPrinted) {
  rt::RenderOptions options;
  const auto scene = [] { return loadWhitted(32, 24, rt::Antialiasing::Stratified, 1); };
  testing::internal::CaptureStderr();
  const Outcome out = renderShared(3, scene, options, {0, 1, 2});
  const std::string printed = testing::internal::GetCapturedStderr();
  for (int status : out.statuses) EXPECT_EQ(status, 2);
  EXPECT_EQ(printed, "rt: no such file\n");
}

}  // namespace
