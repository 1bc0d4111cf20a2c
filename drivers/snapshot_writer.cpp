#include "drivers/snapshot_writer.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

#include "drivers/atomic_file.hpp"
#include "drivers/hdf5_handle.hpp"

namespace coagflow::io {
namespace {

constexpr int kFormatVersion = 1;

void check_size(std::size_t got, std::size_t want, const char* what) {
  if (got != want)
    throw std::invalid_argument(std::string("SnapshotWriter: ") + what + " has " + std::to_string(got) +
                                " values, expected " + std::to_string(want));
}

void validate(const SnapshotFrame& f, int cells) {
  if (f.n < 0) throw std::invalid_argument("SnapshotWriter: negative particle count");
  const auto n = static_cast<std::size_t>(f.n);
  check_size(f.position.size(), 3 * n, "position");
  check_size(f.velocity.size(), 3 * n, "velocity");
  check_size(f.angular_velocity.size(), 3 * n, "angular_velocity");
  check_size(f.radius.size(), n, "radius");
  check_size(f.cluster_id.size(), n, "cluster_id");
  check_size(f.wall_attached.size(), n, "wall_attached");
  if (f.cells != cells)
    throw std::invalid_argument("SnapshotWriter: frame has " + std::to_string(f.cells) +
                                " fluid cells per side, the file " + std::to_string(cells));
  const auto c3 = static_cast<std::size_t>(cells) * cells * cells;
  check_size(f.fluid_velocity.size(), 3 * c3, "fluid_velocity");
  check_size(f.fluid_pressure.size(), c3, "fluid_pressure");
  check_size(f.fluid_volume_fraction.size(), c3, "fluid_volume_fraction");
}

// Does frame `name` hold everything append() writes, with consistent shapes?
// Returns its particle count, or -1 when it is incomplete or unreadable.
int complete_frame_particles(hid_t snapshots, const std::string& name, int cells, double* time) {
  try {
    h5::Handle g = h5::open_group(snapshots, name);
    *time = h5::read_attribute<double>(g.get(), "time", H5T_NATIVE_DOUBLE);
    h5::read_attribute<double>(g.get(), "tGphi", H5T_NATIVE_DOUBLE);
    h5::read_attribute<long long>(g.get(), "step", H5T_NATIVE_LLONG);
    const auto pos = h5::dataset_dims(g.get(), "particles/position");
    if (pos.size() != 2 || pos[1] != 3) return -1;
    const hsize_t n = pos[0];
    for (const char* v : {"velocity", "angular_velocity"})
      if (h5::dataset_dims(g.get(), std::string("particles/") + v) != std::vector<hsize_t>{n, 3}) return -1;
    for (const char* s : {"radius", "cluster_id", "wall_attached"})
      if (h5::dataset_dims(g.get(), std::string("particles/") + s) != std::vector<hsize_t>{n}) return -1;
    if (cells > 0) {
      const auto c = static_cast<hsize_t>(cells);
      if (h5::dataset_dims(g.get(), "fluid/velocity") != std::vector<hsize_t>{c, c, c, 3}) return -1;
      for (const char* s : {"pressure", "volume_fraction"})
        if (h5::dataset_dims(g.get(), std::string("fluid/") + s) != std::vector<hsize_t>{c, c, c}) return -1;
    }
    return static_cast<int>(n);
  } catch (const std::exception&) {
    return -1;
  }
}

long long frame_step(hid_t snapshots, const std::string& name) {
  h5::Handle g = h5::open_group(snapshots, name);
  return h5::read_attribute<long long>(g.get(), "step", H5T_NATIVE_LLONG);
}

h5::Handle open_for_append(const std::string& path) {
  auto fapl = h5::file_access(true);
  return h5::Handle(H5Fopen(path.c_str(), H5F_ACC_RDWR, fapl.get()), H5Fclose, "open '" + path + "' for writing");
}

// Closing writes the held metadata; its status matters (a full disk shows here).
void close_file(h5::Handle& file, const std::string& path) {
  h5::check(H5Fflush(file.get(), H5F_SCOPE_GLOBAL), "write '" + path + "' to disk");
  file.reset();
}

void write_vec(hid_t g, const char* name, const std::vector<double>& v, hsize_t rows) {
  h5::write_dataset(g, name, H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, {rows, 3}, v.data());
}

std::string fmt_double(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

}  // namespace

std::string SnapshotWriter::frame_name(int index) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%06d", index);
  return buf;
}

SnapshotWriter::SnapshotWriter(const std::string& run_dir, double box_L, int cells, bool resume)
    : run_dir_(run_dir), box_L_(box_L), cells_(cells) {
  if (!(box_L > 0)) throw std::invalid_argument("SnapshotWriter: box length must be positive");
  if (cells < 0) throw std::invalid_argument("SnapshotWriter: negative cell count");
  if (resume && ::access(h5_path().c_str(), F_OK) == 0)
    reopen_file();
  else
    create_file();
  write_xdmf();
}

void SnapshotWriter::create_file() {
  h5::QuietErrors quiet;
  const std::string path = h5_path();
  auto fapl = h5::file_access(true);
  h5::Handle file(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get()), H5Fclose, "create '" + path + "'");
  h5::write_attribute(file.get(), "box", box_L_);
  h5::write_attribute(file.get(), "cells", cells_);
  h5::write_attribute(file.get(), "format_version", kFormatVersion);
  h5::create_group(file.get(), "snapshots");
  if (cells_ > 0) {
    // Cell centres, in the fluid arrays' [i][j][k] order (see the header).
    const auto c = static_cast<std::size_t>(cells_);
    const double dx = box_L_ / cells_;
    std::vector<double> centres(c * c * c * 3);
    for (std::size_t i = 0; i < c; ++i)
      for (std::size_t j = 0; j < c; ++j)
        for (std::size_t k = 0; k < c; ++k) {
          double* p = &centres[((i * c + j) * c + k) * 3];
          p[0] = (static_cast<double>(i) + 0.5) * dx;
          p[1] = (static_cast<double>(j) + 0.5) * dx;
          p[2] = (static_cast<double>(k) + 0.5) * dx;
        }
    const auto hc = static_cast<hsize_t>(c);
    h5::Handle grid = h5::create_group(file.get(), "grid");
    h5::write_dataset(grid.get(), "cell_centres", H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, {hc, hc, hc, 3}, centres.data());
    grid.reset();
  }
  close_file(file, path);
  frames_.clear();
}

void SnapshotWriter::reopen_file() {
  h5::QuietErrors quiet;
  const std::string path = h5_path();
  auto fapl = h5::file_access(true);
  const hid_t id = H5Fopen(path.c_str(), H5F_ACC_RDWR, fapl.get());
  const std::string why = id < 0 ? h5::error_detail() : "";  // before another HDF5 call clears it
  fapl.reset();
  if (id < 0) {
    // Keep the damaged file for inspection and start over; the checkpoint,
    // not this file, carries the state the run resumes from.
    std::string aside = path + ".unreadable";
    for (int k = 1; ::access(aside.c_str(), F_OK) == 0; ++k) aside = path + ".unreadable" + std::to_string(k);
    if (std::rename(path.c_str(), aside.c_str()) != 0)
      throw std::runtime_error("'" + path + "' does not open as HDF5 and cannot be moved aside");
    notice_ = "'" + path + "' did not open as HDF5 (" + why + "); moved it to '" + aside +
              "' and started a new snapshot file";
    create_file();
    return;
  }
  h5::Handle file(id, H5Fclose, "open '" + path + "'");
  const double box = h5::read_attribute<double>(file.get(), "box", H5T_NATIVE_DOUBLE);
  const int cells = h5::read_attribute<int>(file.get(), "cells", H5T_NATIVE_INT);
  if (cells != cells_ || std::fabs(box - box_L_) > 1e-12 * box_L_)
    throw std::runtime_error("cannot continue '" + path + "': it holds box " + fmt_double(box) + " m with " +
                             std::to_string(cells) + " cells, the run has box " + fmt_double(box_L_) + " m with " +
                             std::to_string(cells_) + " cells");
  h5::Handle snapshots = h5::open_group(file.get(), "snapshots");
  frames_.clear();
  int index = 0;
  for (;; ++index) {
    const std::string name = frame_name(index);
    if (H5Lexists(snapshots.get(), name.c_str(), H5P_DEFAULT) <= 0) break;
    double time = 0;
    const int n = complete_frame_particles(snapshots.get(), name, cells_, &time);
    if (n < 0) break;
    frames_.push_back({index, time, n});
  }
  // Whatever follows the last complete frame is the remains of a killed append.
  int removed = 0;
  for (int k = index;; ++k) {
    const std::string name = frame_name(k);
    if (H5Lexists(snapshots.get(), name.c_str(), H5P_DEFAULT) <= 0) break;
    h5::check(H5Ldelete(snapshots.get(), name.c_str(), H5P_DEFAULT), "remove incomplete frame " + name);
    ++removed;
  }
  if (removed > 0) notice_ = "removed " + std::to_string(removed) + " incomplete frame(s) from '" + path + "'";
  snapshots.reset();
  close_file(file, path);
}

void SnapshotWriter::append(const SnapshotFrame& f) {
  validate(f, cells_);
  h5::QuietErrors quiet;
  const std::string path = h5_path();
  const int index = frames();
  const std::string name = frame_name(index);
  {
    h5::Handle file = open_for_append(path);
    h5::Handle snapshots = h5::open_group(file.get(), "snapshots");
    // Left over from an append that failed part-way (say, a full disk): replace it.
    if (H5Lexists(snapshots.get(), name.c_str(), H5P_DEFAULT) > 0)
      h5::check(H5Ldelete(snapshots.get(), name.c_str(), H5P_DEFAULT), "replace frame " + name);
    // The Polyvertex connectivity 0..n-1 (the Xdmf3 readers make no vertex
    // cells without it), one shared dataset per particle count.
    const std::string vertices = "grid/polyvertex_" + std::to_string(f.n);
    if (H5Lexists(file.get(), "grid", H5P_DEFAULT) <= 0) h5::create_group(file.get(), "grid");
    if (H5Lexists(file.get(), vertices.c_str(), H5P_DEFAULT) <= 0) {
      std::vector<int> iota(static_cast<std::size_t>(f.n));
      for (int i = 0; i < f.n; ++i) iota[static_cast<std::size_t>(i)] = i;
      h5::write_dataset(file.get(), vertices, H5T_NATIVE_INT, H5T_STD_I32LE, {static_cast<hsize_t>(f.n)}, iota.data());
    }
    // The frame is built as an anonymous group, flushed, and only then linked
    // under /snapshots: a run killed while it writes the frame's datasets
    // leaves an unreachable object, not a listed frame with a torn header
    // (seen in tests/test_io.cpp's SIGKILL test). What remains exposed is the
    // link itself and the final flush.
    h5::Handle frame(H5Gcreate_anon(snapshots.get(), H5P_DEFAULT, H5P_DEFAULT), H5Gclose, "create frame " + name);
    h5::write_attribute(frame.get(), "time", f.time);
    h5::write_attribute(frame.get(), "tGphi", f.tGphi);
    h5::write_attribute(frame.get(), "step", f.step);
    {
      const auto n = static_cast<hsize_t>(f.n);
      h5::Handle p = h5::create_group(frame.get(), "particles");
      write_vec(p.get(), "position", f.position, n);
      write_vec(p.get(), "velocity", f.velocity, n);
      write_vec(p.get(), "angular_velocity", f.angular_velocity, n);
      h5::write_dataset(p.get(), "radius", H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, {n}, f.radius.data());
      h5::write_dataset(p.get(), "cluster_id", H5T_NATIVE_INT, H5T_STD_I32LE, {n}, f.cluster_id.data());
      h5::write_dataset(p.get(), "wall_attached", H5T_NATIVE_INT, H5T_STD_I32LE, {n}, f.wall_attached.data());
    }
    if (cells_ > 0) {
      const auto c = static_cast<hsize_t>(cells_);
      h5::Handle g = h5::create_group(frame.get(), "fluid");
      h5::write_dataset(g.get(), "velocity", H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, {c, c, c, 3}, f.fluid_velocity.data());
      h5::write_dataset(g.get(), "pressure", H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, {c, c, c}, f.fluid_pressure.data());
      h5::write_dataset(g.get(), "volume_fraction", H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, {c, c, c},
                        f.fluid_volume_fraction.data());
    }
    h5::check(H5Fflush(file.get(), H5F_SCOPE_GLOBAL), "flush frame " + name);
    h5::check(H5Olink(frame.get(), snapshots.get(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT), "link frame " + name);
    frame.reset();
    snapshots.reset();
    close_file(file, path);
  }
  frames_.push_back({index, f.time, f.n});
  write_xdmf();  // only now: the XDMF never names a frame the .h5 lacks
}

int SnapshotWriter::drop_frames_after_step(long long step) {
  h5::QuietErrors quiet;
  const std::string path = h5_path();
  h5::Handle file = open_for_append(path);
  h5::Handle snapshots = h5::open_group(file.get(), "snapshots");
  std::size_t keep = 0;
  while (keep < frames_.size() && frame_step(snapshots.get(), frame_name(frames_[keep].index)) <= step) ++keep;
  const int dropped = static_cast<int>(frames_.size() - keep);
  for (std::size_t k = frames_.size(); k-- > keep;)
    h5::check(H5Ldelete(snapshots.get(), frame_name(frames_[k].index).c_str(), H5P_DEFAULT),
              "remove frame " + frame_name(frames_[k].index));
  snapshots.reset();
  close_file(file, path);
  frames_.resize(keep);
  write_xdmf();
  return dropped;
}

std::string SnapshotWriter::xdmf_text(const std::string& h5_name, const std::vector<FrameInfo>& frames, int cells) {
  auto item = [&](const std::string& dims, const char* number_type, int precision, const std::string& h5_path) {
    return "<DataItem Dimensions=\"" + dims + "\" NumberType=\"" + number_type + "\" Precision=\"" +
           std::to_string(precision) + "\" Format=\"HDF\">" + h5_name + ":" + h5_path + "</DataItem>";
  };
  std::ostringstream x;
  x << "<?xml version=\"1.0\" ?>\n"
    << "<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n"
    << "<Xdmf Version=\"2.0\">\n"
    << " <Domain>\n";
  if (!frames.empty()) {
    x << "  <Grid Name=\"particles\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
    for (const auto& fr : frames) {
      const std::string base = "/snapshots/" + frame_name(fr.index) + "/particles/";
      const std::string n = std::to_string(fr.n);
      x << "   <Grid Name=\"particles_" << frame_name(fr.index) << "\" GridType=\"Uniform\">\n"
        << "    <Time Value=\"" << fmt_double(fr.time) << "\"/>\n"
        << "    <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << n << "\" NodesPerElement=\"1\">\n"
        << "     " << item(n, "Int", 4, "/grid/polyvertex_" + n) << "\n"
        << "    </Topology>\n"
        << "    <Geometry GeometryType=\"XYZ\">\n"
        << "     " << item(n + " 3", "Float", 8, base + "position") << "\n"
        << "    </Geometry>\n";
      for (const char* v : {"velocity", "angular_velocity"})
        x << "    <Attribute Name=\"" << v << "\" AttributeType=\"Vector\" Center=\"Node\">\n"
          << "     " << item(n + " 3", "Float", 8, base + v) << "\n"
          << "    </Attribute>\n";
      x << "    <Attribute Name=\"radius\" AttributeType=\"Scalar\" Center=\"Node\">\n"
        << "     " << item(n, "Float", 8, base + "radius") << "\n"
        << "    </Attribute>\n";
      for (const char* s : {"cluster_id", "wall_attached"})
        x << "    <Attribute Name=\"" << s << "\" AttributeType=\"Scalar\" Center=\"Node\">\n"
          << "     " << item(n, "Int", 4, base + s) << "\n"
          << "    </Attribute>\n";
      x << "   </Grid>\n";
    }
    x << "  </Grid>\n";
    if (cells > 0) {
      const std::string c = std::to_string(cells);
      const std::string c3 = c + " " + c + " " + c;
      x << "  <Grid Name=\"fluid\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
      for (const auto& fr : frames) {
        const std::string base = "/snapshots/" + frame_name(fr.index) + "/fluid/";
        x << "   <Grid Name=\"fluid_" << frame_name(fr.index) << "\" GridType=\"Uniform\">\n"
          << "    <Time Value=\"" << fmt_double(fr.time) << "\"/>\n"
          << "    <Topology TopologyType=\"3DSMesh\" Dimensions=\"" << c3 << "\"/>\n"
          << "    <Geometry GeometryType=\"XYZ\">\n"
          << "     " << item(c3 + " 3", "Float", 8, "/grid/cell_centres") << "\n"
          << "    </Geometry>\n"
          << "    <Attribute Name=\"velocity\" AttributeType=\"Vector\" Center=\"Node\">\n"
          << "     " << item(c3 + " 3", "Float", 8, base + "velocity") << "\n"
          << "    </Attribute>\n";
        for (const char* s : {"pressure", "volume_fraction"})
          x << "    <Attribute Name=\"" << s << "\" AttributeType=\"Scalar\" Center=\"Node\">\n"
            << "     " << item(c3, "Float", 8, base + s) << "\n"
            << "    </Attribute>\n";
        x << "   </Grid>\n";
      }
      x << "  </Grid>\n";
    }
  }
  x << " </Domain>\n"
    << "</Xdmf>\n";
  return x.str();
}

void SnapshotWriter::write_xdmf() const { write_text_atomic(xdmf_path(), xdmf_text("snapshots.h5", frames_, cells_)); }

}  // namespace coagflow::io
