#pragma once
// Particle snapshots for viewing: <output>/snapshots/snapshot-<step>.h5 (parallel HDF5, rows by
// id) and <output>/snapshots.xdmf, an XDMF sidecar listing every snapshot as one time series,
// which ParaView opens (docs/output-files.md).
#include <cstdint>
#include <string>
#include <vector>

#include "pardem/core/types.hpp"
#include "pardem/parallel/comm.hpp"

namespace pardem::io {

struct SnapshotRow {
  GlobalId id = 0;
  std::int32_t contacts = 0;
  double x[3] = {0, 0, 0};  // position in [0, L)
  double radius = 0;
  double v[3] = {0, 0, 0}, w[3] = {0, 0, 0}, f[3] = {0, 0, 0};
};

// Collective. Writes the snapshot of `step` and rewrites the XDMF sidecar (rank 0) to list every
// snapshot file of the directory.
void write_snapshot(const Comm& comm, const std::string& output_dir, std::int64_t step, double time,
                    const Vec3& box, std::int64_t n, const std::vector<SnapshotRow>& rows);

}  // namespace pardem::io
