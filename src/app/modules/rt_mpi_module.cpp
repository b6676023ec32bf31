// librt_mpi.so: MPI_COMM_WORLD behind rt_mpi_module.h's table.
#include "rt_mpi_module.h"

#include <mpi.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <list>
#include <vector>

#ifndef RT_BUILD_ID
#error "RT_BUILD_ID must give the build's id, which rt carries too"
#endif

extern "C" __attribute__((visibility("default"))) const char rt_mpi_build_id[] = RT_BUILD_ID;

namespace {

// Sends in flight, each with its own copy of the bytes until it completes.
struct PendingSend {
  std::vector<unsigned char> bytes;
  MPI_Request request = MPI_REQUEST_NULL;
};
std::list<PendingSend> pending;

// Completed sends are dropped; the rest stay.
void reap() {
  for (auto it = pending.begin(); it != pending.end();) {
    int done = 0;
    MPI_Test(&it->request, &done, MPI_STATUS_IGNORE);
    it = done ? pending.erase(it) : std::next(it);
  }
}

int send(int to, int tag, const void* bytes, size_t size) {
  reap();
  if (size > size_t(1) << 30) return 1;  // one message is one int count of bytes
  PendingSend& p = pending.emplace_back();
  p.bytes.assign(static_cast<const unsigned char*>(bytes),
                 static_cast<const unsigned char*>(bytes) + size);
  return MPI_Isend(p.bytes.data(), int(size), MPI_BYTE, to, tag, MPI_COMM_WORLD, &p.request) !=
         MPI_SUCCESS;
}

int probe(int from, int block, int* source, int* tag, size_t* size) {
  MPI_Status status;
  const int src = from == RT_MPI_ANY_SOURCE ? MPI_ANY_SOURCE : from;
  if (block) {
    if (MPI_Probe(src, MPI_ANY_TAG, MPI_COMM_WORLD, &status) != MPI_SUCCESS) return -1;
  } else {
    int found = 0;
    if (MPI_Iprobe(src, MPI_ANY_TAG, MPI_COMM_WORLD, &found, &status) != MPI_SUCCESS) return -1;
    if (!found) return 0;
  }
  int count = 0;
  MPI_Get_count(&status, MPI_BYTE, &count);
  *source = status.MPI_SOURCE;
  *tag = status.MPI_TAG;
  *size = size_t(count);
  return 1;
}

int receive(int from, int tag, void* bytes, size_t size) {
  return MPI_Recv(bytes, int(size), MPI_BYTE, from, tag, MPI_COMM_WORLD, MPI_STATUS_IGNORE) !=
         MPI_SUCCESS;
}

int flush() {
  int failed = 0;
  for (PendingSend& p : pending) failed |= MPI_Wait(&p.request, MPI_STATUS_IGNORE) != MPI_SUCCESS;
  pending.clear();
  return failed;
}

int finalize() {
  const int failed = flush();
  return MPI_Finalize() != MPI_SUCCESS || failed;
}

void abortAll(int status) { MPI_Abort(MPI_COMM_WORLD, status); }

rt_mpi_v1 table{0, 1, send, probe, receive, flush, finalize, abortAll};

}  // namespace

extern "C" __attribute__((visibility("default"))) const rt_mpi_v1* rt_mpi_open_v1(
    char* error, size_t error_capacity) {
  // Shared memory sends messages of up to 32 KB eagerly (rt's pixel messages are at most 30 KB),
  // unless the user chose otherwise: distributed_render.cpp says why.
  setenv("OMPI_MCA_btl_vader_eager_limit", "32768", 0);
  int provided = 0;
  if (MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided) != MPI_SUCCESS) {
    if (error_capacity > 0) std::snprintf(error, error_capacity, "MPI_Init_thread failed");
    return nullptr;
  }
  // Errors return codes rather than aborting inside MPI, so rt can say what failed.
  MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_RETURN);
  MPI_Comm_rank(MPI_COMM_WORLD, &table.rank);
  MPI_Comm_size(MPI_COMM_WORLD, &table.size);
  return &table;
}
