// The C interface of the MPI module (librt_mpi.so), the one part of rt that links MPI. rt loads
// it only when started by mpirun (app/mpi_communicator.cpp), so a process started otherwise never
// maps Open MPI and the libraries it pulls in. Plain C types only; nothing is thrown across this
// interface. Every call comes from the thread that opened the module (MPI_THREAD_FUNNELED).
#pragma once

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

// The exported names, for dlsym; the suffix versions the interface (a changed table gets a new
// name, so a stale module fails to load instead of being called wrongly).
#define RT_MPI_OPEN_SYMBOL "rt_mpi_open_v1"
// The exported build id: a NUL-terminated string, the RT_BUILD_ID the module was built with.
#define RT_MPI_BUILD_ID_SYMBOL "rt_mpi_build_id"
extern const char rt_mpi_build_id[];

// Any source, for receive and probe.
#define RT_MPI_ANY_SOURCE (-1)

// What the module does, as MPI does it on MPI_COMM_WORLD.
struct rt_mpi_v1 {
  int rank;
  int size;
  // Sends size bytes to rank `to` with `tag` (>= 0) without waiting: the bytes are copied, and the
  // send completes in the background (flush waits for all). Returns 0, or nonzero on failure.
  int (*send)(int to, int tag, const void* bytes, size_t size);
  // Waits (block != 0) or looks (block == 0) for a message from `from` (or any source): its
  // source, tag and size. Returns 1 when there is one, 0 when not (only without block), or
  // negative on failure.
  int (*probe)(int from, int block, int* source, int* tag, size_t* size);
  // Receives the message probe found: size bytes from `from` with `tag`. Returns 0, or nonzero.
  int (*receive)(int from, int tag, void* bytes, size_t size);
  // Waits for every send to complete. Returns 0, or nonzero.
  int (*flush)(void);
  // MPI_Finalize, after flush. Returns 0, or nonzero.
  int (*finalize)(void);
  // MPI_Abort: ends every rank of the job with `status`.
  void (*abort)(int status);
};

// MPI_Init_thread (MPI_THREAD_FUNNELED), once. Returns the table, or NULL with a message of at
// most error_capacity bytes (NUL-terminated) in error.
typedef const struct rt_mpi_v1* (*rt_mpi_open_fn)(char* error, size_t error_capacity);
const struct rt_mpi_v1* rt_mpi_open_v1(char* error, size_t error_capacity);

#ifdef __cplusplus
}
#endif
