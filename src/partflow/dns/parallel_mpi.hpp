// Private to dns/*.cpp built with PARTFLOW_DNS_MPI: the MPI communicator behind a Communicator.
#pragma once

#include <mpi.h>

#include "partflow/dns/parallel.hpp"

namespace partflow::dns {

struct Communicator::Impl {
  MPI_Comm comm = MPI_COMM_NULL;
};

/// The MPI communicator of `c` (MPI_COMM_SELF for the one-rank serial Communicator).
inline MPI_Comm mpi_comm(const Communicator& c) { return c.impl() ? c.impl()->comm : MPI_COMM_SELF; }

}  // namespace partflow::dns
