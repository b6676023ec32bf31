// The Communicator of a process mpirun started: MPI_COMM_WORLD through rt's MPI module
// (modules/rt_mpi_module.h), loaded only then, so rt started otherwise never maps Open MPI.
#pragma once

#include <memory>

#include "communicator.h"

namespace rt {

// Whether mpirun (Open MPI's, or a PMIx launcher) started this process: its environment says.
bool startedByMpirun();

// The world's communicator when started by mpirun, else null. Throws std::runtime_error naming
// the module and the reason when it cannot be loaded or MPI cannot start. MPI is finalized when
// the communicator is destroyed.
std::unique_ptr<Communicator> openMpiCommunicator();

}  // namespace rt
