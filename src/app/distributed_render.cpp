#include "distributed_render.h"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <stdexcept>

#include "process_clock.h"
#include "terminal_text.h"

namespace rt {

namespace {

enum Tag : int { kStatus = 1, kGo = 2, kTiles = 3, kPixels = 4, kFinal = 5 };

double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// Bytes appended and read back in order; a read past the end is a broken message.
struct Writer {
  std::vector<unsigned char> bytes;
  template <class T>
  void put(const T& value) {
    const auto* p = reinterpret_cast<const unsigned char*>(&value);
    bytes.insert(bytes.end(), p, p + sizeof(T));
  }
  void putString(const std::string& s) {
    put(uint32_t(s.size()));
    bytes.insert(bytes.end(), s.begin(), s.end());
  }
};

struct Reader {
  const std::vector<unsigned char>& bytes;
  size_t at = 0;
  template <class T>
  T get() {
    T value;
    need(sizeof(T));
    std::memcpy(&value, bytes.data() + at, sizeof(T));
    at += sizeof(T);
    return value;
  }
  std::string getString() {
    const auto n = get<uint32_t>();
    need(n);
    std::string s(reinterpret_cast<const char*>(bytes.data()) + at, n);
    at += n;
    return s;
  }
  void need(size_t n) const {
    if (n > bytes.size() - at) throw std::runtime_error("MPI: a message ends early");
  }
  bool done() const { return at == bytes.size(); }
};

Message expect(Communicator& comm, int from, int tag) {
  Message m = comm.receive(from);
  if (m.tag != tag)
    throw std::runtime_error("MPI: rank " + std::to_string(m.from) + " sent message " +
                             std::to_string(m.tag) + " where " + std::to_string(tag) + " was due");
  return m;
}

void putFigures(Writer& w, const RankFigures& f) {
  w.put(f.tiles);
  w.put(f.rays);
  w.put(f.busySeconds);
  w.put(f.bytesSent);
  w.put(f.primitiveTests);
}

// What putFigures wrote, in its order.
void getFigures(Reader& r, RankFigures& f) {
  f.tiles = r.get<uint64_t>();
  f.rays = r.get<RayCounters>();
  f.busySeconds = r.get<double>();
  f.bytesSent = r.get<uint64_t>();
  f.primitiveTests = r.get<uint64_t>();
}

std::string hostName() {
  char name[256] = "";
  ::gethostname(name, sizeof name - 1);
  return name;
}

// What LostRankReport's handler reads: fixed storage, async-signal-safe calls only.
constexpr int kMaxWatched = 1024;
int watchedPids[kMaxWatched];
std::atomic<int> watchedCount{0};  // lock-free: read by the handler
struct sigaction previousActions[3];
constexpr int kWatchedSignals[3] = {SIGTERM, SIGINT, SIGHUP};

void writeText(const char* text) {
  for (size_t n = std::strlen(text); n > 0;) {
    const ssize_t k = ::write(STDERR_FILENO, text, n);
    if (k <= 0) return;
    text += k, n -= size_t(k);
  }
}

// Decimal digits of v into out (at least 12 bytes).
void formatInt(long v, char* out) {
  char digits[24];
  int n = 0;
  do digits[n++] = char('0' + v % 10), v /= 10;
  while (v > 0);
  for (int i = 0; i < n; ++i) out[i] = digits[n - 1 - i];
  out[n] = '\0';
}

void onTerminatingSignal(int sig) {
  const int savedErrno = errno;
  bool named = false;
  const int watched = watchedCount.load();
  for (int rank = 1; rank < watched; ++rank) {
    if (watchedPids[rank] <= 0) continue;
    if (::kill(watchedPids[rank], 0) == 0 || errno != ESRCH) continue;
    char number[24];
    writeText("rt: rank ");
    formatInt(rank, number);
    writeText(number);
    writeText(" (process ");
    formatInt(watchedPids[rank], number);
    writeText(number);
    writeText(") ended before the render finished; no image was written\n");
    named = true;
  }
  if (!named)
    writeText(
        "rt: stopped by a signal before the render finished (under mpirun, a rank that ends "
        "stops the job; mpirun without -q names it); no image was written\n");
  for (int i = 0; i < 3; ++i)
    if (kWatchedSignals[i] == sig) ::sigaction(sig, &previousActions[i], nullptr);
  ::raise(sig);
  errno = savedErrno;  // when the restored action lets the process go on
}

}  // namespace

void LostRankReport::watch(const std::vector<int>& workerPids) {
  const int count = int(std::min<size_t>(workerPids.size(), kMaxWatched));
  watchedCount = 0;  // the handler reads no slot while it is being filled
  for (int i = 0; i < count; ++i) watchedPids[i] = workerPids[size_t(i)];
  watchedCount = count;
}

LostRankReport::LostRankReport() {
  watchedCount = 0;
  struct sigaction action {};
  action.sa_handler = onTerminatingSignal;
  sigemptyset(&action.sa_mask);
  for (int i = 0; i < 3; ++i) {
    ::sigaction(kWatchedSignals[i], nullptr, &previousActions[i]);
    // an ignored signal (nohup) stays ignored
    if (previousActions[i].sa_handler != SIG_IGN) ::sigaction(kWatchedSignals[i], &action, nullptr);
  }
}

LostRankReport::~LostRankReport() {
  for (int i = 0; i < 3; ++i) ::sigaction(kWatchedSignals[i], &previousActions[i], nullptr);
}

Settlement settle(Communicator& comm, int status, const std::vector<std::string>& messages,
                  int threads) {
  Settlement s;
  if (comm.rank() != 0) {
    Writer w;
    w.put(int32_t(status));
    w.put(int32_t(threads));
    w.put(int32_t(::getpid()));
    w.putString(hostName());
    w.put(uint32_t(messages.size()));
    for (const std::string& m : messages) w.putString(m);
    comm.send(0, kStatus, w.bytes);
    Reader r{expect(comm, 0, kGo).bytes};
    s.status = r.get<int32_t>();
    return s;
  }
  s.workerThreads.assign(size_t(comm.size()), 1);
  s.workerPids.assign(size_t(comm.size()), 0);
  const std::string host = hostName();
  int chosen = status;
  for (int rank = 1; rank < comm.size(); ++rank) {
    const Message m = expect(comm, rank, kStatus);
    Reader r{m.bytes};
    const auto workerStatus = r.get<int32_t>();
    s.workerThreads[size_t(rank)] = std::max(1, int(r.get<int32_t>()));
    const auto pid = r.get<int32_t>();
    if (r.getString() == host) s.workerPids[size_t(rank)] = pid;
    const auto n = r.get<uint32_t>();
    std::vector<std::string> theirs;
    for (uint32_t i = 0; i < n; ++i) theirs.push_back(r.getString());
    if (chosen == 0 && workerStatus != 0) {
      chosen = workerStatus;
      for (const std::string& line : theirs)
        std::fprintf(stderr, "rt: rank %d: %s\n", rank, printable(line).c_str());
    }
  }
  if (status != 0)
    for (const std::string& line : messages)
      std::fprintf(stderr, "rt: %s\n", printable(line).c_str());
  Writer go;
  go.put(int32_t(chosen));
  for (int rank = 1; rank < comm.size(); ++rank) comm.send(rank, kGo, go.bytes);
  s.status = chosen;
  return s;
}

// ---- the pixels of a batch ----

namespace {

// A message of pixels holds whole tiles and at most this many bytes (a lone tile with AOVs is 11
// KB). Open MPI sends a message up to its eager limit at once, without the receiver; a larger one
// waits on both sides to progress, and a worker progresses only between batches, so rank 0 would
// stall in its receive for a batch's time. The MPI module raises shared memory's eager limit from
// 4 KB to 32 KB (TCP's is 64 KB).
constexpr size_t kMaxPixelMessage = 30000;

// The tiles' pixels to rank 0, in messages of at most kMaxPixelMessage bytes.
void sendTiles(Communicator& comm, const std::vector<size_t>& tiles, const RenderResult& result,
               int width, int height, const PixelWindow& window) {
  const bool aovs = result.aovs.selection.any();
  const size_t perPixel = sizeof(Color) + (aovs ? sizeof(PixelAov) : 0);
  Writer w;
  for (const size_t index : tiles) {
    const PixelWindow t = tileWindow(index, width, height, window);
    const size_t bytes = 8 + size_t(t.x1 - t.x0) * size_t(t.y1 - t.y0) * perPixel;
    if (!w.bytes.empty() && w.bytes.size() + bytes > kMaxPixelMessage) {
      comm.send(0, kPixels, w.bytes);
      w.bytes.clear();
    }
    w.put(uint64_t(index));
    for (int y = t.y0; y < t.y1; ++y)
      for (int x = t.x0; x < t.x1; ++x) {
        w.put(result.image.at(x, y));
        if (aovs) w.put(result.aovs.pixels[size_t(y) * size_t(width) + size_t(x)]);
      }
  }
  if (!w.bytes.empty()) comm.send(0, kPixels, w.bytes);
}

// The tiles' pixels into `result`; how many tiles.
size_t unpackTiles(Reader& r, RenderResult& result, int width, int height,
                   const PixelWindow& window) {
  const bool aovs = result.aovs.selection.any();
  const size_t tiles = tileCount(width, height);
  size_t count = 0;
  while (!r.done()) {
    const auto index = r.get<uint64_t>();
    if (index >= tiles) throw std::runtime_error("MPI: a tile index out of range");
    const PixelWindow t = tileWindow(size_t(index), width, height, window);
    for (int y = t.y0; y < t.y1; ++y)
      for (int x = t.x0; x < t.x1; ++x) {
        result.image.at(x, y) = r.get<Color>();
        if (aovs) result.aovs.at(x, y) = r.get<PixelAov>();
      }
    ++count;
  }
  return count;
}

}  // namespace

// ---- rank 0 ----

CoordinatorFeed::CoordinatorFeed(Communicator& comm, int width, int height,
                                 const PixelWindow& window, int ownThreads,
                                 std::vector<int> workerThreads)
    : comm_(comm),
      width_(width),
      height_(height),
      window_(window),
      // with no worker, rank 0 renders whatever it was asked
      ownBatch_(ownThreads > 0 || comm.size() == 1 ? size_t(std::max(1, ownThreads)) : 0) {
  for (size_t i = 0; i < tileCount(width, height); ++i) {
    const PixelWindow t = tileWindow(i, width, height, window);
    if (t.x0 < t.x1 && t.y0 < t.y1) queue_.push_back(i);
  }
  const auto ranks = size_t(comm.size());
  workerBatch_.assign(ranks, 1);
  for (size_t r = 1; r < ranks && r < workerThreads.size(); ++r)
    workerBatch_[r] = size_t(2 * std::max(1, workerThreads[r]));
  inFlight_.assign(ranks, 0);
  figures_.resize(ranks);
  for (size_t r = 0; r < ranks; ++r) figures_[r].rank = int(r);
}

void CoordinatorFeed::sendBatch(int worker) {
  const size_t n = std::min(workerBatch_[size_t(worker)], queue_.size() - nextTile_);
  if (n == 0) return;
  Writer w;
  for (size_t i = 0; i < n; ++i) w.put(uint64_t(queue_[nextTile_ + i]));
  nextTile_ += n;
  comm_.send(worker, kTiles, w.bytes);
  inFlight_[size_t(worker)] += n;
}

void CoordinatorFeed::handle(const Message& m, RenderResult& result) {
  if (m.tag != kPixels || m.from <= 0 || m.from >= comm_.size() || inFlight_[size_t(m.from)] == 0)
    throw std::runtime_error("MPI: rank " + std::to_string(m.from) +
                             " sent an unexpected message " + std::to_string(m.tag));
  Reader r{m.bytes};
  const size_t tiles = unpackTiles(r, result, width_, height_, window_);
  if (result.firstTileSinceStart < 0) {  // rank 0 may render none (--coordinator-only)
    result.firstTileSinceStart = secondsSinceProcessStart();
    result.firstTileUnix = unixSeconds();
  }
  size_t& inFlight = inFlight_[size_t(m.from)];
  if (tiles > inFlight)
    throw std::runtime_error("MPI: rank " + std::to_string(m.from) +
                             " sent tiles it was not given");
  inFlight -= tiles;
  // three batches in flight while tiles last: the next once the oldest is back
  while (inFlight <= 2 * workerBatch_[size_t(m.from)] && nextTile_ < queue_.size())
    sendBatch(m.from);
}

std::vector<size_t> CoordinatorFeed::next(RenderResult& result) {
  if (!started_) {
    started_ = true;
    for (int pass = 0; pass < 3; ++pass)
      for (int w = 1; w < comm_.size(); ++w) sendBatch(w);
  }
  while (std::optional<Message> m = comm_.poll()) handle(*m, result);
  // Serving only: each result answered at once, until every tile is handed out.
  while (ownBatch_ == 0 && nextTile_ < queue_.size())
    handle(comm_.receive(Communicator::kAnyRank), result);
  if (nextTile_ < queue_.size()) {
    const size_t n = std::min(ownBatch_, queue_.size() - nextTile_);
    std::vector<size_t> batch(queue_.begin() + std::ptrdiff_t(nextTile_),
                              queue_.begin() + std::ptrdiff_t(nextTile_ + n));
    nextTile_ += n;
    batchStart_ = now();
    return batch;
  }
  // No tile left to hand out: the workers' last batches, then their figures.
  for (int w = 1; w < comm_.size(); ++w)
    while (inFlight_[size_t(w)] > 0) handle(comm_.receive(w), result);
  for (int w = 1; w < comm_.size(); ++w) comm_.send(w, kTiles, {});
  figures_[0].rays = result.rays;  // rank 0's own, before the workers' are added
  for (int w = 1; w < comm_.size(); ++w) {
    Reader r{expect(comm_, w, kFinal).bytes};
    RankFigures& f = figures_[size_t(w)];
    getFigures(r, f);
    result.rays += f.rays;
  }
  figures_[0].bytesSent = comm_.bytesSent();
  return {};
}

void CoordinatorFeed::traced(const std::vector<size_t>& tiles, RenderResult&) {
  figures_[0].tiles += tiles.size();
  figures_[0].busySeconds += now() - batchStart_;
}

// ---- the workers ----

std::vector<size_t> WorkerFeed::next(RenderResult& result) {
  Reader r{expect(comm_, 0, kTiles).bytes};
  std::vector<size_t> batch;
  while (!r.done()) batch.push_back(size_t(r.get<uint64_t>()));
  if (batch.empty()) {
    own_.rays = result.rays;
    Writer w;
    own_.bytesSent = comm_.bytesSent();
    own_.primitiveTests = primitiveTests_ ? primitiveTests_() : 0;
    putFigures(w, own_);
    comm_.send(0, kFinal, w.bytes);
    return {};
  }
  const size_t tiles = tileCount(width_, height_);
  for (const size_t index : batch)
    if (index >= tiles) throw std::runtime_error("MPI: a tile index out of range");
  batchStart_ = now();
  return batch;
}

void WorkerFeed::traced(const std::vector<size_t>& tiles, RenderResult& result) {
  own_.busySeconds += now() - batchStart_;
  own_.tiles += tiles.size();
  sendTiles(comm_, tiles, result, width_, height_, window_);
}

}  // namespace rt
