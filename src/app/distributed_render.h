// A render shared by the ranks of a Communicator (image-parallel, the scene replicated): every
// rank loads the scene and builds its own BVH; rank 0 hands out tiles in the renderer's order,
// a batch at a time with three batches in flight per worker, renders tiles itself between serving
// them, gathers the workers' pixels into its framebuffer and alone writes the outputs. Every
// pixel depends only on its position, so the image is bit-identical to a one-process render.
// Ranks exchange raw floats: every rank must run on the same architecture.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "communicator.h"
#include "ray_counters.h"
#include "renderer.h"

namespace rt {

// What one rank did in a distributed render (rank 0's own included), for the stats.
struct RankFigures {
  int rank = 0;
  uint64_t tiles = 0;
  RayCounters rays;
  double busySeconds = 0;  // tracing its tiles
  uint64_t bytesSent = 0;
  uint64_t primitiveTests = 0;  // the naive backend's ray-primitive tests
};

// The outcome of every rank's steps before rendering (the command line, loading, building),
// settled once by all ranks: rank 0 gathers them and answers with the status every rank exits
// with (0: render). When rank 0 failed, only its messages are printed; else the first failed
// worker's, as "rank N: …". Workers print nothing themselves. `threads`: this rank's.
struct Settlement {
  int status = 0;
  std::vector<int> workerThreads;  // on rank 0: each worker's threads, by rank
  // on rank 0: each worker's process id, when it runs on rank 0's host (else 0), by rank
  std::vector<int> workerPids;
};

// While one lives on rank 0, a terminating signal (mpirun sends SIGTERM to every rank when one
// dies, and mpirun -q says nothing) prints which workers on this host are gone, or that a rank
// may have ended, before the process ends as the signal would end it. From the start until the
// image is rendered: the image writer's own handler (which removes temporary files) takes over
// afterwards. A signal ignored when it was made (nohup) stays ignored.
class LostRankReport {
 public:
  LostRankReport();
  // The workers to look for (by rank; 0 for one on another host), once rank 0 knows them.
  void watch(const std::vector<int>& workerPids);
  ~LostRankReport();
  LostRankReport(const LostRankReport&) = delete;
  LostRankReport& operator=(const LostRankReport&) = delete;
};
Settlement settle(Communicator& comm, int status, const std::vector<std::string>& messages,
                  int threads);

// Rank 0's feed: the tiles of the image (those inside `window`), shared out. With ownThreads 0
// rank 0 renders none while there is a worker (--coordinator-only).
class CoordinatorFeed : public TileFeed {
 public:
  CoordinatorFeed(Communicator& comm, int width, int height, const PixelWindow& window,
                  int ownThreads, std::vector<int> workerThreads);
  std::vector<size_t> next(RenderResult& result) override;
  void traced(const std::vector<size_t>& tiles, RenderResult& result) override;
  // Every rank's figures, rank 0's first, once the render is done.
  const std::vector<RankFigures>& figures() const { return figures_; }

 private:
  void handle(const Message& m, RenderResult& result);
  void sendBatch(int worker);

  Communicator& comm_;
  int width_, height_;
  PixelWindow window_;
  std::vector<size_t> queue_;  // the tiles not yet handed out, in order
  size_t nextTile_ = 0;
  size_t ownBatch_;
  std::vector<size_t> workerBatch_, inFlight_;  // by rank: tiles per batch, tiles out
  std::vector<RankFigures> figures_;
  bool started_ = false;
  double batchStart_ = 0;
};

// A worker's feed: the batches rank 0 sends, their pixels sent back.
class WorkerFeed : public TileFeed {
 public:
  // `primitiveTests` reads this rank's intersector's count when the render is done.
  WorkerFeed(Communicator& comm, int width, int height, const PixelWindow& window,
             std::function<uint64_t()> primitiveTests)
      : comm_(comm),
        width_(width),
        height_(height),
        window_(window),
        primitiveTests_(std::move(primitiveTests)) {}
  std::vector<size_t> next(RenderResult& result) override;
  void traced(const std::vector<size_t>& tiles, RenderResult& result) override;

 private:
  Communicator& comm_;
  int width_, height_;
  PixelWindow window_;
  std::function<uint64_t()> primitiveTests_;
  RankFigures own_;
  double batchStart_ = 0;
};

}  // namespace rt
