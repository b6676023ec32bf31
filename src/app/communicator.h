// Messages between the processes of one distributed render (ranks 0 … size − 1): what a
// distributed render needs of MPI, so that it runs over MPI (mpi_communicator.h) or, in tests,
// over threads of one process.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

namespace rt {

struct Message {
  int from = 0;
  int tag = 0;
  std::vector<unsigned char> bytes;
};

class Communicator {
 public:
  static constexpr int kAnyRank = -1;
  virtual ~Communicator() = default;
  virtual int rank() const = 0;
  virtual int size() const = 0;
  // Sends `bytes` to rank `to` with `tag` (>= 0), without waiting for it to be received.
  virtual void send(int to, int tag, const std::vector<unsigned char>& bytes) = 0;
  // The next message from `from` (or any rank), waiting for it.
  virtual Message receive(int from) = 0;
  // The next message from any rank, if one has arrived.
  virtual std::optional<Message> poll() = 0;
  // Every byte sent so far.
  virtual uint64_t bytesSent() const = 0;
  // Ends every rank of the job with `status` (a rank that failed after the settlement).
  [[noreturn]] virtual void abort(int status) = 0;
};

}  // namespace rt
