#pragma once
// Particle snapshots for viewing: <output>/snapshots/snapshot-<step>.h5 (parallel HDF5, rows by
// id) and <output>/snapshots.xdmf, an XDMF sidecar listing every snapshot as one time series,
// which ParaView opens (docs/output-files.md).
#include <cmath>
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
  double radius = 0, mass = 0;
  double v[3] = {0, 0, 0}, w[3] = {0, 0, 0}, f[3] = {0, 0, 0};
};

// One touching contact, as the force loop computed it (a < b).
struct SnapshotContact {
  GlobalId a = 0, b = 0;
  double branch[3] = {0, 0, 0};  // x_a - x_b through the periodic image
  double fn = 0;                 // normal force (along n = branch / |branch|)
  double ft[3] = {0, 0, 0};      // tangential force on a
  std::int64_t sliding = 0;      // the force routine's Coulomb flag (always 1 for mu = 0)
};

struct SnapshotInfo {
  std::int64_t step = 0;
  double time = 0, tau = NAN, mu = 0, kn = 0, kt = 0;
  Vec3 box = Vec3::Ones();
  std::int64_t particles = 0;
};

// Collective. Writes the snapshot and rewrites the XDMF sidecar (rank 0) to list every snapshot
// file of the directory. `contacts`: every contact once over all ranks, any order.
void write_snapshot(const Comm& comm, const std::string& output_dir, const SnapshotInfo& info,
                    const std::vector<SnapshotRow>& rows, const std::vector<SnapshotContact>& contacts);

}  // namespace pardem::io
