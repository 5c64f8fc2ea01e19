#include "pardem/io/snapshot.hpp"

#include <dirent.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "hdf5_util.hpp"
#include "pardem/core/error.hpp"
#include "pardem/core/log.hpp"
#include "pardem/parallel/redistribute.hpp"

namespace pardem::io {

namespace {

struct Entry {
  std::int64_t step;
  double time;
  std::int64_t n;
  std::string file;  // relative to the output directory
};

// The XDMF (version 3) description of every snapshot file: one temporal collection of point sets.
void write_xdmf(const std::string& path, const std::vector<Entry>& entries) {
  std::ofstream x(path + ".tmp");
  x << "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n <Domain>\n"
    << "  <Grid Name=\"particles\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (const Entry& e : entries) {
    const std::string n = std::to_string(e.n);
    auto item = [&](const char* name, int width, const char* type, int precision) {
      std::string dims = width == 1 ? n : n + " " + std::to_string(width);
      return "<DataItem Dimensions=\"" + dims + "\" NumberType=\"" + type + "\" Precision=\"" +
             std::to_string(precision) + "\" Format=\"HDF\">" + e.file + ":/" + name + "</DataItem>";
    };
    x << "   <Grid Name=\"step " << e.step << "\" GridType=\"Uniform\">\n"
      << "    <Time Value=\"" << format("%.17g", e.time) << "\"/>\n"
      << "    <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << n << "\"/>\n"
      << "    <Geometry GeometryType=\"XYZ\">" << item("position", 3, "Float", 8) << "</Geometry>\n";
    const struct {
      const char* name;
      int width;
      const char* type;
      int prec;
    } attrs[] = {{"radius", 1, "Float", 8},   {"mass", 1, "Float", 8},
                 {"velocity", 3, "Float", 8}, {"angular_velocity", 3, "Float", 8},
                 {"force", 3, "Float", 8},    {"contact_count", 1, "Int", 4},
                 {"id", 1, "UInt", 4}};
    for (const auto& a : attrs)
      x << "    <Attribute Name=\"" << a.name << "\" AttributeType=\"" << (a.width == 3 ? "Vector" : "Scalar")
        << "\" Center=\"Node\">" << item(a.name, a.width, a.type, a.prec) << "</Attribute>\n";
    x << "   </Grid>\n";
  }
  x << "  </Grid>\n </Domain>\n</Xdmf>\n";
  x.close();
  std::rename((path + ".tmp").c_str(), path.c_str());
}

std::vector<Entry> list_snapshots(const std::string& dir) {
  std::vector<Entry> out;
  DIR* d = opendir((dir + "/snapshots").c_str());
  if (!d) return out;
  std::vector<std::string> names;
  while (dirent* e = readdir(d)) {
    const std::string n = e->d_name;
    if (n.rfind("snapshot-", 0) == 0 && n.size() > 3 && n.substr(n.size() - 3) == ".h5") names.push_back(n);
  }
  closedir(d);
  std::sort(names.begin(), names.end());
  for (const std::string& n : names) {
    hid_t f = H5Fopen((dir + "/snapshots/" + n).c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    if (f < 0) continue;
    try {
      out.push_back({h5::read_int_attribute(f, "step"), h5::read_double_attribute(f, "time"),
                     h5::read_int_attribute(f, "particles"), "snapshots/" + n});
    } catch (const std::exception&) {}
    H5Fclose(f);
  }
  return out;
}

// The particle datasets of this rank's block of ids.
void write_particle_columns(const Comm& comm, hid_t file, const std::vector<SnapshotRow>& block, std::int64_t n) {
  const std::int64_t begin = block_begin(n, comm.size(), comm.rank()), count = static_cast<std::int64_t>(block.size());
  std::vector<std::uint32_t> id(block.size());
  std::vector<std::int32_t> ncontact(block.size());
  std::vector<double> x(3 * block.size()), r(block.size()), m(block.size()), v(3 * block.size()), w(3 * block.size()),
      f(3 * block.size());
  for (size_t k = 0; k < block.size(); ++k) {
    id[k] = block[k].id;
    ncontact[k] = block[k].contacts;
    r[k] = block[k].radius;
    m[k] = block[k].mass;
    for (int a = 0; a < 3; ++a) {
      x[3 * k + a] = block[k].x[a];
      v[3 * k + a] = block[k].v[a];
      w[3 * k + a] = block[k].w[a];
      f[3 * k + a] = block[k].f[a];
    }
  }
  const hid_t d = H5T_NATIVE_DOUBLE;
  h5::write_rows(comm, file, "id", H5T_NATIVE_UINT32, 4, n, 1, begin, count, id.data(), "particle id");
  h5::write_rows(comm, file, "position", d, 8, n, 3, begin, count, x.data(), "position in [0, L)");
  h5::write_rows(comm, file, "radius", d, 8, n, 1, begin, count, r.data(), "radius");
  h5::write_rows(comm, file, "mass", d, 8, n, 1, begin, count, m.data(), "mass");
  h5::write_rows(comm, file, "velocity", d, 8, n, 3, begin, count, v.data(), "velocity");
  h5::write_rows(comm, file, "angular_velocity", d, 8, n, 3, begin, count, w.data(), "angular velocity");
  h5::write_rows(comm, file, "force", d, 8, n, 3, begin, count, f.data(), "total force");
  h5::write_rows(comm, file, "contact_count", H5T_NATIVE_INT32, 4, n, 1, begin, count, ncontact.data(),
                 "number of touching contacts");
}

// The contact datasets (cs: this rank's block, in (a, b) order; M over all ranks).
void write_contact_columns(const Comm& comm, hid_t g, const std::vector<SnapshotContact>& cs, std::int64_t M) {
  const std::int64_t coff = comm.exscan(static_cast<std::int64_t>(cs.size()));
  const std::int64_t cc = static_cast<std::int64_t>(cs.size());
  const hid_t d = H5T_NATIVE_DOUBLE;
  std::vector<std::uint32_t> pair(2 * cs.size());
  std::vector<double> branch(3 * cs.size()), fn(cs.size()), ft(3 * cs.size());
  std::vector<std::uint8_t> sliding(cs.size());
  for (size_t k = 0; k < cs.size(); ++k) {
    pair[2 * k] = cs[k].a;
    pair[2 * k + 1] = cs[k].b;
    fn[k] = cs[k].fn;
    sliding[k] = cs[k].sliding ? 1 : 0;
    for (int a = 0; a < 3; ++a) {
      branch[3 * k + a] = cs[k].branch[a];
      ft[3 * k + a] = cs[k].ft[a];
    }
  }
  h5::write_rows(comm, g, "pair", H5T_NATIVE_UINT32, 4, M, 2, coff, cc, pair.data(),
                 "particle ids a < b, rows sorted by (a, b)");
  h5::write_rows(comm, g, "branch", d, 8, M, 3, coff, cc, branch.data(),
                 "x_a - x_b through the periodic image, as the force loop computed it");
  h5::write_rows(comm, g, "force_normal", d, 8, M, 1, coff, cc, fn.data(),
                 "normal force f_n (on a, along n = branch / |branch|)");
  h5::write_rows(comm, g, "force_tangential", d, 8, M, 3, coff, cc, ft.data(), "tangential force on a");
  h5::write_rows(comm, g, "sliding", H5T_NATIVE_UINT8, 1, M, 1, coff, cc, sliding.data(),
                 "1 if the contact slid (at the Coulomb limit) in this step; always 1 for mu = 0");
}

}  // namespace

void write_snapshot(const Comm& comm, const std::string& output_dir, const SnapshotInfo& info,
                    const std::vector<SnapshotRow>& rows, const std::vector<SnapshotContact>& contacts) {
  const std::int64_t step = info.step, n = info.particles;
  const std::string dir = output_dir + "/snapshots";
  if (comm.root()) std::filesystem::create_directories(dir);
  comm.barrier();
  const std::string path = dir + format("/snapshot-%012lld.h5", static_cast<long long>(step));
  try {
    const std::vector<SnapshotRow> block = rows_to_id_blocks(comm, rows, n);
    // Contacts to the block of their lower id, sorted there: the file is in (a, b) order.
    std::vector<SnapshotContact> cs =
        send_rows(comm, contacts, [&](const SnapshotContact& c) { return block_of(c.a, n, comm.size()); });
    std::sort(cs.begin(), cs.end(),
              [](const SnapshotContact& p, const SnapshotContact& q) { return p.a != q.a ? p.a < q.a : p.b < q.b; });
    const std::int64_t M = comm.sum(static_cast<std::int64_t>(cs.size()));
    h5::Handle file = h5::create_parallel(comm, path + ".tmp");
    h5::write_attribute(file.get(), "step", step);
    h5::write_attribute(file.get(), "time", info.time);
    h5::write_attribute(file.get(), "tau", info.tau);
    h5::write_attribute(file.get(), "box", info.box.data(), 3);
    h5::write_attribute(file.get(), "particles", n);
    h5::write_attribute(file.get(), "contacts", M);
    h5::write_attribute(file.get(), "mu", info.mu);
    h5::write_attribute(file.get(), "kn", info.kn);
    h5::write_attribute(file.get(), "kt", info.kt);
    write_particle_columns(comm, file.get(), block, n);
    h5::Handle g = h5::create_group(file.get(), "contacts");
    write_contact_columns(comm, g.get(), cs, M);
  } catch (const std::runtime_error& e) {
    throw Error("snapshot " + path + ": " + e.what());
  }
  comm.barrier();
  if (comm.root()) {
    std::rename((path + ".tmp").c_str(), path.c_str());
    write_xdmf(output_dir + "/snapshots.xdmf", list_snapshots(output_dir));
  }
  comm.barrier();
}

}  // namespace pardem::io
