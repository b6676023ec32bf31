#include "mpi_communicator.h"

#include <dlfcn.h>

#include <cstdlib>
#include <stdexcept>
#include <string>

#include "modules/rt_mpi_module.h"
#include "rt_module.h"

#ifndef RT_MPI_MODULE_NAME
#error "RT_MPI_MODULE_NAME must name the MPI module's file"
#endif
#ifndef RT_BUILD_ID
#error "RT_BUILD_ID must give the build's id, which its modules carry too"
#endif

namespace rt {

namespace {

class MpiCommunicator : public Communicator {
 public:
  explicit MpiCommunicator(const rt_mpi_v1& mpi) : mpi_(mpi) {}
  ~MpiCommunicator() override { mpi_.finalize(); }

  int rank() const override { return mpi_.rank; }
  int size() const override { return mpi_.size; }
  void send(int to, int tag, const std::vector<unsigned char>& bytes) override {
    if (mpi_.send(to, tag, bytes.data(), bytes.size()) != 0)
      throw std::runtime_error("MPI: sending " + std::to_string(bytes.size()) + " bytes to rank " +
                               std::to_string(to) + " failed");
    sent_ += bytes.size();
  }
  Message receive(int from) override {
    Message m;
    size_t size = 0;
    if (mpi_.probe(from == kAnyRank ? RT_MPI_ANY_SOURCE : from, 1, &m.from, &m.tag, &size) != 1)
      throw std::runtime_error("MPI: waiting for a message failed");
    take(m, size);
    return m;
  }
  std::optional<Message> poll() override {
    Message m;
    size_t size = 0;
    const int found = mpi_.probe(RT_MPI_ANY_SOURCE, 0, &m.from, &m.tag, &size);
    if (found < 0) throw std::runtime_error("MPI: looking for a message failed");
    if (found == 0) return std::nullopt;
    take(m, size);
    return m;
  }
  uint64_t bytesSent() const override { return sent_; }
  [[noreturn]] void abort(int status) override {
    mpi_.abort(status);
    std::_Exit(status);  // MPI_Abort does not return; should it, this rank still ends
  }

 private:
  void take(Message& m, size_t size) {
    m.bytes.resize(size);
    if (mpi_.receive(m.from, m.tag, m.bytes.data(), size) != 0)
      throw std::runtime_error("MPI: receiving " + std::to_string(size) + " bytes from rank " +
                               std::to_string(m.from) + " failed");
  }

  const rt_mpi_v1& mpi_;
  uint64_t sent_ = 0;
};

}  // namespace

bool startedByMpirun() { return std::getenv("OMPI_COMM_WORLD_SIZE") || std::getenv("PMIX_RANK"); }

std::unique_ptr<Communicator> openMpiCommunicator() {
  if (!startedByMpirun()) return nullptr;
  std::string reason;
  const std::string path = rtModulePath(RT_MPI_MODULE_NAME, reason);
  void* handle =
      path.empty() ? nullptr : loadRtModule(path, RT_MPI_BUILD_ID_SYMBOL, RT_BUILD_ID, reason);
  const auto open =
      handle ? reinterpret_cast<rt_mpi_open_fn>(dlsym(handle, RT_MPI_OPEN_SYMBOL)) : nullptr;
  if (handle && !open) reason = "it lacks " RT_MPI_OPEN_SYMBOL;
  const rt_mpi_v1* mpi = nullptr;
  char error[256] = "";
  if (open && !(mpi = open(error, sizeof error))) reason = error;
  if (!mpi)
    throw std::runtime_error("started by mpirun, but cannot load the MPI module " +
                             (path.empty() ? std::string(RT_MPI_MODULE_NAME) : path) + ": " +
                             reason);
  return std::make_unique<MpiCommunicator>(*mpi);
}

}  // namespace rt
