// io/checkpoint owns checkpoint files: the magic number of the format and
// the durable write (temporary file, fsync, rename, fsync of the
// directory), so that a kill at any moment leaves either the old
// checkpoint or the new one, never half of one. What goes into a
// checkpoint is decided by the owners of the state (Simulation,
// NeighborList, TimeSeries, Distributions) through save/load members over
// core/byte_stream.
#pragma once

#include <cstdint>
#include <string>

#include "partflow/core/byte_stream.hpp"

namespace partflow {

using CheckpointError = ByteStreamError;

/// First bytes of every checkpoint; the number changes with the format.
inline constexpr std::uint64_t checkpoint_magic = 0x34544b5043464c50ULL;  // "PLFCPKT4"

/// Write the stream to `path` durably (see above).
void write_checkpoint(const std::string& path, const ByteWriter& w);

/// Read a checkpoint file and check its magic number; the reader is
/// positioned after it.
ByteReader read_checkpoint(const std::string& path);

}  // namespace partflow
