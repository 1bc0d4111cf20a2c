// Run-folder writers: atomic text files, HDF5 snapshots + XDMF, checkpoints,
// the time-series CSV, and what a killed run leaves behind.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "drivers/atomic_file.hpp"
#include "drivers/checkpoint.hpp"
#include "drivers/snapshot_writer.hpp"
#include "drivers/timeseries_writer.hpp"

namespace fs = std::filesystem;
using namespace coagflow::io;

namespace {

// A fresh folder under the build tree for one test.
std::string fresh_dir(const std::string& name) {
  const fs::path dir = fs::path(COAGFLOW_BINARY_DIR) / "tests" / "io_tmp" / (name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir.string();
}

// The folder of one test, removed afterwards unless the test failed (then it
// stays for a look).
struct ScopedDir {
  std::string path;
  explicit ScopedDir(const std::string& name) : path(fresh_dir(name)) {}
  ~ScopedDir() {
    if (!::testing::Test::HasFailure()) {
      std::error_code ignored;
      fs::remove_all(path, ignored);
    }
  }
};

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void write_raw(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << bytes;
}

std::vector<std::string> folder_entries(const std::string& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

// A Python that has h5py ("" when none): the independent reader needs it.
std::string python_with_h5py() {
  std::vector<std::string> candidates;
  if (const char* env = std::getenv("COAGFLOW_PYTHON")) candidates.push_back(env);
  candidates.push_back("python3");
  candidates.push_back("/usr/bin/python3");
  for (const auto& py : candidates)
    if (std::system((py + " -c 'import h5py, numpy' >/dev/null 2>&1").c_str()) == 0) return py;
  return "";
}

int run_reader(const std::string& py, const std::string& run_dir, const std::string& extra) {
  const std::string cmd = py + " " COAGFLOW_SOURCE_DIR "/tests/read_snapshots.py '" + run_dir + "' " + extra;
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// ---- plain HDF5 C-API reading, independent of the writers' helpers ----
struct H5File {
  hid_t id;
  explicit H5File(const std::string& path) {
    H5E_auto2_t f;
    void* d;
    H5Eget_auto2(H5E_DEFAULT, &f, &d);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    id = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    H5Eset_auto2(H5E_DEFAULT, f, d);
  }
  ~H5File() {
    if (id >= 0) H5Fclose(id);
  }
};

std::vector<hsize_t> dims_of(hid_t file, const std::string& path) {
  hid_t ds = H5Dopen2(file, path.c_str(), H5P_DEFAULT);
  EXPECT_GE(ds, 0) << path;
  hid_t sp = H5Dget_space(ds);
  std::vector<hsize_t> dims(H5Sget_simple_extent_ndims(sp));
  H5Sget_simple_extent_dims(sp, dims.data(), nullptr);
  H5Sclose(sp);
  H5Dclose(ds);
  return dims;
}

template <class T>
std::vector<T> read_all(hid_t file, const std::string& path, hid_t mem_type, hid_t expected_class) {
  hid_t ds = H5Dopen2(file, path.c_str(), H5P_DEFAULT);
  EXPECT_GE(ds, 0) << path;
  hid_t type = H5Dget_type(ds);
  EXPECT_EQ(H5Tget_class(type), expected_class) << path;
  H5Tclose(type);
  std::size_t count = 1;
  for (auto d : dims_of(file, path)) count *= d;
  std::vector<T> v(count);
  if (count) {
    EXPECT_GE(H5Dread(ds, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()), 0) << path;
  }
  H5Dclose(ds);
  return v;
}
std::vector<double> read_doubles(hid_t f, const std::string& p) {
  return read_all<double>(f, p, H5T_NATIVE_DOUBLE, H5T_FLOAT);
}
std::vector<int> read_ints(hid_t f, const std::string& p) { return read_all<int>(f, p, H5T_NATIVE_INT, H5T_INTEGER); }

template <class T>
T read_attr(hid_t loc, const std::string& obj, const std::string& name, hid_t mem_type) {
  hid_t a = H5Aopen_by_name(loc, obj.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT);
  EXPECT_GE(a, 0) << obj << "@" << name;
  T v{};
  H5Aread(a, mem_type, &v);
  H5Aclose(a);
  return v;
}

bool link_exists(hid_t file, const std::string& path) {
  H5E_auto2_t f;
  void* d;
  H5Eget_auto2(H5E_DEFAULT, &f, &d);
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const bool yes = H5Lexists(file, path.c_str(), H5P_DEFAULT) > 0;
  H5Eset_auto2(H5E_DEFAULT, f, d);
  return yes;
}

// Known, frame-dependent values in every field, so a swapped or stale
// dataset cannot pass.
SnapshotFrame make_frame(int k, int n, int cells) {
  SnapshotFrame f;
  f.time = 1e-7 * (k + 1) / 3.0;
  f.tGphi = 0.01 * k + 1.0 / 7.0;
  f.step = 1000LL * k + 17;
  f.n = n;
  for (int i = 0; i < n; ++i) {
    for (int c = 0; c < 3; ++c) {
      f.position.push_back(1e-6 * (k + 0.1 * i + 0.01 * c) / 3.0);
      f.velocity.push_back(-0.5 * k + 0.25 * i - c / 3.0);
      f.angular_velocity.push_back(1e5 * std::sin(1.0 + k + i + 0.3 * c));
    }
    f.radius.push_back(125e-9 * (1.0 + 0.001 * i + 1e-5 * k));
    f.cluster_id.push_back((i * 7 + k) % 5);
    f.wall_attached.push_back((i + k) % 2);
  }
  f.cells = cells;
  const int c3 = cells * cells * cells;
  for (int m = 0; m < c3; ++m) {
    for (int c = 0; c < 3; ++c) f.fluid_velocity.push_back(0.001 * m - 0.1 * k + c / 7.0);
    f.fluid_pressure.push_back(101325.0 + m + 0.5 * k);
    f.fluid_volume_fraction.push_back(std::fmod(0.013 * m + 0.07 * k, 0.6));
  }
  return f;
}

// Every dataset and attribute of frame `index` equals `f`.
void expect_frame(hid_t file, int index, const SnapshotFrame& f) {
  const std::string g = "/snapshots/" + SnapshotWriter::frame_name(index);
  ASSERT_TRUE(link_exists(file, "/snapshots") && link_exists(file, g)) << g;
  EXPECT_EQ(read_attr<double>(file, g, "time", H5T_NATIVE_DOUBLE), f.time);
  EXPECT_EQ(read_attr<double>(file, g, "tGphi", H5T_NATIVE_DOUBLE), f.tGphi);
  EXPECT_EQ(read_attr<long long>(file, g, "step", H5T_NATIVE_LLONG), f.step);
  const auto n = static_cast<hsize_t>(f.n);
  EXPECT_EQ(dims_of(file, g + "/particles/position"), (std::vector<hsize_t>{n, 3}));
  EXPECT_EQ(dims_of(file, g + "/particles/velocity"), (std::vector<hsize_t>{n, 3}));
  EXPECT_EQ(dims_of(file, g + "/particles/angular_velocity"), (std::vector<hsize_t>{n, 3}));
  EXPECT_EQ(dims_of(file, g + "/particles/radius"), (std::vector<hsize_t>{n}));
  EXPECT_EQ(read_doubles(file, g + "/particles/position"), f.position);
  EXPECT_EQ(read_doubles(file, g + "/particles/velocity"), f.velocity);
  EXPECT_EQ(read_doubles(file, g + "/particles/angular_velocity"), f.angular_velocity);
  EXPECT_EQ(read_doubles(file, g + "/particles/radius"), f.radius);
  EXPECT_EQ(read_ints(file, g + "/particles/cluster_id"), f.cluster_id);
  EXPECT_EQ(read_ints(file, g + "/particles/wall_attached"), f.wall_attached);
  if (f.cells > 0) {
    const auto c = static_cast<hsize_t>(f.cells);
    EXPECT_EQ(dims_of(file, g + "/fluid/velocity"), (std::vector<hsize_t>{c, c, c, 3}));
    EXPECT_EQ(dims_of(file, g + "/fluid/pressure"), (std::vector<hsize_t>{c, c, c}));
    EXPECT_EQ(dims_of(file, g + "/fluid/volume_fraction"), (std::vector<hsize_t>{c, c, c}));
    EXPECT_EQ(read_doubles(file, g + "/fluid/velocity"), f.fluid_velocity);
    EXPECT_EQ(read_doubles(file, g + "/fluid/pressure"), f.fluid_pressure);
    EXPECT_EQ(read_doubles(file, g + "/fluid/volume_fraction"), f.fluid_volume_fraction);
  } else {
    EXPECT_FALSE(link_exists(file, g + "/fluid"));
  }
}

int count_frames(hid_t file) {
  int k = 0;
  while (link_exists(file, "/snapshots/" + SnapshotWriter::frame_name(k))) ++k;
  return k;
}

int count_substr(const std::string& text, const std::string& what) {
  int count = 0;
  for (auto pos = text.find(what); pos != std::string::npos; pos = text.find(what, pos + 1)) ++count;
  return count;
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

}  // namespace

// ---------------------------------------------------------------- atomic text

TEST(AtomicFile, WritesExactContentAndLeavesNoTemporary) {
  const ScopedDir scoped_dir("atomic");
  const std::string& dir = scoped_dir.path;
  const std::string path = dir + "/summary.json";
  std::string content = "{\"a\": 1}\n\xce\xb3 line two\r\n";
  content.push_back('\0');
  content += "after a NUL";
  write_text_atomic(path, content);
  EXPECT_EQ(read_file(path), content);
  EXPECT_EQ(folder_entries(dir), std::vector<std::string>{"summary.json"});
  struct stat st {};
  ASSERT_EQ(::stat(path.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0644u) << "run-folder files are readable by everyone";

  write_text_atomic(path, "");
  EXPECT_EQ(read_file(path), "");
  EXPECT_EQ(folder_entries(dir), std::vector<std::string>{"summary.json"});
}

TEST(AtomicFile, OldFileStaysWholeUntilTheRename) {
  const ScopedDir scoped_dir("atomic_replace");
  const std::string& dir = scoped_dir.path;
  const std::string path = dir + "/scene.toml";
  write_text_atomic(path, "old = 1\n");
  bool hook_ran = false;
  replace_file_atomically(
      path, path + ".tmp", [](const std::string& tmp) { write_raw(tmp, "new = 2\n"); },
      [&](const std::string& tmp) {
        hook_ran = true;
        EXPECT_EQ(read_file(path), "old = 1\n");  // the reader still sees the whole old file
        EXPECT_EQ(read_file(tmp), "new = 2\n");
      });
  EXPECT_TRUE(hook_ran);
  EXPECT_EQ(read_file(path), "new = 2\n");
  EXPECT_EQ(folder_entries(dir), std::vector<std::string>{"scene.toml"});

  // A failure before the rename keeps the old file and removes the temporary.
  EXPECT_THROW(replace_file_atomically(
                   path, path + ".tmp", [](const std::string& tmp) { write_raw(tmp, "half"); },
                   [](const std::string&) { throw std::runtime_error("killed"); }),
               std::runtime_error);
  EXPECT_EQ(read_file(path), "new = 2\n");
  EXPECT_EQ(folder_entries(dir), std::vector<std::string>{"scene.toml"});
}

TEST(AtomicFile, MissingFolderIsAClearError) {
  const ScopedDir scoped_dir("atomic_missing");
  const std::string& dir = scoped_dir.path;
  try {
    write_text_atomic(dir + "/no/such/folder/x.txt", "x");
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no/such/folder/x.txt"), std::string::npos) << e.what();
  }
}

// ------------------------------------------------------------------ snapshots

class SnapshotRoundTrip : public ::testing::TestWithParam<int> {};

TEST_P(SnapshotRoundTrip, EveryDatasetAndAttributeReadsBack) {
  const int cells = GetParam();
  const ScopedDir scoped_dir("snap_roundtrip_c" + std::to_string(cells));
  const std::string& dir = scoped_dir.path;
  const double L = 7.7e-6;
  std::vector<SnapshotFrame> written;
  {
    SnapshotWriter w(dir, L, cells, false);
    EXPECT_EQ(w.frames(), 0);
    for (int k = 0; k < 3; ++k) {
      written.push_back(make_frame(k, 5 + 3 * k, cells));  // the particle count may change
      w.append(written.back());
      EXPECT_EQ(w.frames(), k + 1);
    }
  }
  EXPECT_EQ(folder_entries(dir), (std::vector<std::string>{"snapshots.h5", "snapshots.xdmf"}));
  {
    H5File file(dir + "/snapshots.h5");
    ASSERT_GE(file.id, 0);
    EXPECT_EQ(read_attr<double>(file.id, "/", "box", H5T_NATIVE_DOUBLE), L);
    EXPECT_EQ(read_attr<int>(file.id, "/", "cells", H5T_NATIVE_INT), cells);
    EXPECT_EQ(count_frames(file.id), 3);
    for (int k = 0; k < 3; ++k) expect_frame(file.id, k, written[k]);
    if (cells > 0) {
      // The XDMF geometry: cell centres at (index + 1/2) dx in [i][j][k] = (x, y, z) order.
      const auto centres = read_doubles(file.id, "/grid/cell_centres");
      const double dx = L / cells;
      const int i = 2, j = 1, k = 3;
      const double* p = &centres[((i * cells + j) * cells + k) * 3];
      EXPECT_DOUBLE_EQ(p[0], 2.5 * dx);
      EXPECT_DOUBLE_EQ(p[1], 1.5 * dx);
      EXPECT_DOUBLE_EQ(p[2], 3.5 * dx);
    }
  }
  const std::string xdmf = read_file(dir + "/snapshots.xdmf");
  EXPECT_EQ(count_substr(xdmf, "<Time Value="), cells > 0 ? 6 : 3);
  EXPECT_EQ(count_substr(xdmf, "snapshots.h5:/snapshots/000002/particles/position"), 1);

  const std::string py = python_with_h5py();
  if (py.empty()) GTEST_SKIP() << "no python3 with h5py: independent reader not run";
  EXPECT_EQ(run_reader(py, dir, "--frames 3"), 0);
}
INSTANTIATE_TEST_SUITE_P(FluidAndNoFluid, SnapshotRoundTrip, ::testing::Values(4, 0));

// The same reader under pvpython also opens the XDMF with ParaView's own
// readers and checks every value's position (skipped where ParaView is absent).
TEST(SnapshotWriter, ParaViewShowsEveryValueInItsPlace) {
  if (std::system("pvpython --version >/dev/null 2>&1") != 0) GTEST_SKIP() << "no pvpython (ParaView)";
  const ScopedDir scoped_dir("snap_paraview");
  const std::string& dir = scoped_dir.path;
  {
    SnapshotWriter w(dir, 3e-6, 4, false);
    for (int k = 0; k < 3; ++k) w.append(make_frame(k, 5 + k, 4));
  }
  const std::string cmd = "pvpython --force-offscreen-rendering " COAGFLOW_SOURCE_DIR "/tests/read_snapshots.py '" +
                          dir + "' --frames 3 --paraview";
  const int status = std::system(cmd.c_str());
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << cmd;
}

TEST(SnapshotWriter, RejectsInconsistentFramesBeforeWriting) {
  const ScopedDir scoped_dir("snap_reject");
  const std::string& dir = scoped_dir.path;
  SnapshotWriter w(dir, 1e-6, 3, false);
  SnapshotFrame bad = make_frame(0, 4, 3);
  bad.radius.pop_back();
  EXPECT_THROW(w.append(bad), std::invalid_argument);
  SnapshotFrame no_fluid = make_frame(0, 4, 0);
  EXPECT_THROW(w.append(no_fluid), std::invalid_argument);
  EXPECT_EQ(w.frames(), 0);
  w.append(make_frame(0, 4, 3));
  H5File file(dir + "/snapshots.h5");
  EXPECT_EQ(count_frames(file.id), 1);
}

TEST(SnapshotWriter, ResumeContinuesTheFrameIndices) {
  const ScopedDir scoped_dir("snap_resume");
  const std::string& dir = scoped_dir.path;
  const int cells = 3;
  {
    SnapshotWriter w(dir, 2e-6, cells, false);
    w.append(make_frame(0, 6, cells));
    w.append(make_frame(1, 6, cells));
  }
  {
    SnapshotWriter w(dir, 2e-6, cells, true);
    EXPECT_EQ(w.frames(), 2);
    EXPECT_EQ(w.notice(), "");
    w.append(make_frame(2, 6, cells));
    EXPECT_EQ(w.frames(), 3);
  }
  {
    H5File file(dir + "/snapshots.h5");
    EXPECT_EQ(count_frames(file.id), 3);
    for (int k = 0; k < 3; ++k) expect_frame(file.id, k, make_frame(k, 6, cells));
  }
  EXPECT_EQ(count_substr(read_file(dir + "/snapshots.xdmf"), "<Grid Name=\"particles_"), 3);

  // Frames written after the checkpoint the run resumes from are dropped, then rewritten.
  {
    SnapshotWriter w(dir, 2e-6, cells, true);
    EXPECT_EQ(w.drop_frames_after_step(make_frame(1, 6, cells).step), 1);
    EXPECT_EQ(w.frames(), 2);
    w.append(make_frame(2, 6, cells));
  }
  {
    H5File file(dir + "/snapshots.h5");
    EXPECT_EQ(count_frames(file.id), 3);
    expect_frame(file.id, 2, make_frame(2, 6, cells));
  }
  const std::string py = python_with_h5py();
  if (py.empty()) GTEST_SKIP() << "no python3 with h5py: independent reader not run";
  EXPECT_EQ(run_reader(py, dir, "--frames 3"), 0);
}

TEST(SnapshotWriter, ResumeWithAnotherGridIsRefused) {
  const ScopedDir scoped_dir("snap_resume_mismatch");
  const std::string& dir = scoped_dir.path;
  { SnapshotWriter w(dir, 2e-6, 3, false); }
  EXPECT_THROW(SnapshotWriter(dir, 2e-6, 4, true), std::runtime_error);
  EXPECT_THROW(SnapshotWriter(dir, 3e-6, 3, true), std::runtime_error);
}

TEST(SnapshotWriter, ResumeRepairsAnIncompleteLastFrame) {
  const ScopedDir scoped_dir("snap_resume_partial");
  const std::string& dir = scoped_dir.path;
  {
    SnapshotWriter w(dir, 2e-6, 0, false);
    w.append(make_frame(0, 4, 0));
  }
  {  // The remains of a killed append: a frame group without its datasets.
    hid_t f = H5Fopen((dir + "/snapshots.h5").c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    hid_t g = H5Gcreate2(f, "/snapshots/000001", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    H5Gclose(g);
    H5Fclose(f);
  }
  SnapshotWriter w(dir, 2e-6, 0, true);
  EXPECT_EQ(w.frames(), 1);
  EXPECT_NE(w.notice().find("incomplete"), std::string::npos) << w.notice();
  w.append(make_frame(1, 4, 0));
  H5File file(dir + "/snapshots.h5");
  EXPECT_EQ(count_frames(file.id), 2);
  expect_frame(file.id, 1, make_frame(1, 4, 0));
}

TEST(SnapshotWriter, ResumeMovesAnUnreadableFileAside) {
  const ScopedDir scoped_dir("snap_resume_garbage");
  const std::string& dir = scoped_dir.path;
  write_raw(dir + "/snapshots.h5", "this is not an HDF5 file\n");
  SnapshotWriter w(dir, 2e-6, 0, true);
  EXPECT_EQ(w.frames(), 0);
  EXPECT_NE(w.notice().find("moved"), std::string::npos) << w.notice();
  EXPECT_EQ(w.notice().find("()"), std::string::npos) << "HDF5's reason is named: " << w.notice();
  EXPECT_EQ(read_file(dir + "/snapshots.h5.unreadable"), "this is not an HDF5 file\n");
  w.append(make_frame(0, 3, 0));
  H5File file(dir + "/snapshots.h5");
  EXPECT_EQ(count_frames(file.id), 1);
}

// ---------------------------------------------------------------- checkpoints

namespace {

CheckpointData sample_checkpoint(long long step) {
  CheckpointData d;
  d.step = step;
  d.time = 1.2345678901234567e-6 * (step + 1);
  d.scene_toml = "[scene]\nn_particles = 12\nname = \"a \\\"quoted\\\" value\"\n# \xce\xb3 = 1e-4\n";
  d.scalars["t_c/N/3"] = 4.5e-5 + step;
  d.scalars["counter"] = 42;
  d.scalars["neg_zero"] = -0.0;
  d.scalars["tiny"] = std::numeric_limits<double>::denorm_min();
  d.scalars["unset"] = std::numeric_limits<double>::quiet_NaN();
  d.scalars["inf"] = -std::numeric_limits<double>::infinity();
  for (int i = 0; i < 12; ++i) d.real_arrays["particles/x"].push_back(1e-6 / 3.0 * i + step);
  d.shapes["particles/x"] = {4, 3};
  d.real_arrays["particles/radius"] = {1.25e-7, 1.5e-7, 1.0e-7, 2e-7};  // no shape: 1-D
  d.real_arrays["empty"] = {};
  d.int_arrays["contacts/pair"] = {0, 1, 2, (1LL << 62) + 5, -7, 3};
  d.shapes["contacts/pair"] = {3, 2};
  d.int_arrays["particles/cluster"] = {3, 3, -1, 0};
  return d;
}

void expect_same(const CheckpointData& a, const CheckpointData& b) {
  EXPECT_EQ(a.step, b.step);
  EXPECT_TRUE(same_bits(a.time, b.time));
  EXPECT_EQ(a.scene_toml, b.scene_toml);
  ASSERT_EQ(a.scalars.size(), b.scalars.size());
  for (const auto& [name, v] : a.scalars) {
    ASSERT_TRUE(b.scalars.count(name)) << name;
    EXPECT_TRUE(same_bits(v, b.scalars.at(name))) << name << ": " << v << " vs " << b.scalars.at(name);
  }
  EXPECT_EQ(a.real_arrays, b.real_arrays);
  EXPECT_EQ(a.int_arrays, b.int_arrays);
}

}  // namespace

TEST(Checkpoint, RoundTripKeepsEverything) {
  const ScopedDir scoped_dir("checkpoint");
  const std::string& dir = scoped_dir.path;
  const std::string path = dir + "/checkpoint.h5";
  const CheckpointData d = sample_checkpoint(1234567);
  write_checkpoint(path, d);
  EXPECT_EQ(folder_entries(dir), std::vector<std::string>{"checkpoint.h5"});
  const CheckpointData r = read_checkpoint(path);
  expect_same(d, r);
  EXPECT_EQ(r.shapes.at("particles/x"), (std::vector<std::size_t>{4, 3}));
  EXPECT_EQ(r.shapes.at("contacts/pair"), (std::vector<std::size_t>{3, 2}));
  EXPECT_EQ(r.shapes.at("particles/radius"), (std::vector<std::size_t>{4}));
  EXPECT_EQ(r.shapes.at("empty"), (std::vector<std::size_t>{0}));

  CheckpointData bare;  // nothing but defaults, empty scene text
  write_checkpoint(path, bare);
  expect_same(bare, read_checkpoint(path));
}

TEST(Checkpoint, MissingOrDamagedFilesAreClearErrors) {
  const ScopedDir scoped_dir("checkpoint_bad");
  const std::string& dir = scoped_dir.path;
  auto message_of = [](const std::string& path) -> std::string {
    try {
      read_checkpoint(path);
    } catch (const std::runtime_error& e) {
      return e.what();
    }
    return "";
  };
  const std::string missing = message_of(dir + "/checkpoint.h5");
  EXPECT_NE(missing.find("does not exist"), std::string::npos) << missing;
  EXPECT_NE(missing.find("checkpoint.h5"), std::string::npos) << missing;

  write_raw(dir + "/garbage.h5", std::string(4096, 'x'));
  const std::string garbage = message_of(dir + "/garbage.h5");
  EXPECT_NE(garbage.find("not a readable HDF5"), std::string::npos) << garbage;

  write_checkpoint(dir + "/good.h5", sample_checkpoint(5));
  const std::string whole = read_file(dir + "/good.h5");
  write_raw(dir + "/truncated.h5", whole.substr(0, whole.size() / 2));
  EXPECT_NE(message_of(dir + "/truncated.h5").find("checkpoint"), std::string::npos);
  EXPECT_NE(message_of(dir + "/truncated.h5"), "");

  { SnapshotWriter w(dir, 1e-6, 0, false); }  // an HDF5 file, but no checkpoint
  const std::string foreign = message_of(dir + "/snapshots.h5");
  EXPECT_NE(foreign.find("not a coagflow checkpoint"), std::string::npos) << foreign;

  // One flipped byte inside an array fails its checksum instead of resuming from wrong numbers.
  CheckpointData marked;
  marked.real_arrays["marker"] = std::vector<double>(64, 0.123456789012345);
  write_checkpoint(dir + "/marked.h5", marked);
  std::string bytes = read_file(dir + "/marked.h5");
  const double marker = 0.123456789012345;
  const std::string pattern(reinterpret_cast<const char*>(&marker), sizeof marker);
  const auto at = bytes.find(pattern);
  ASSERT_NE(at, std::string::npos);
  bytes[at + 3] ^= 0x10;
  write_raw(dir + "/flipped.h5", bytes);
  const std::string flipped = message_of(dir + "/flipped.h5");
  EXPECT_NE(flipped.find("marker"), std::string::npos) << flipped;
}

TEST(Checkpoint, OverwriteKeepsTheOldFileUntilTheNewOneIsComplete) {
  const ScopedDir scoped_dir("checkpoint_overwrite");
  const std::string& dir = scoped_dir.path;
  const std::string path = dir + "/checkpoint.h5";
  const CheckpointData old_state = sample_checkpoint(100), new_state = sample_checkpoint(200);
  write_checkpoint(path, old_state);
  bool hook_ran = false;
  write_checkpoint(path, new_state, [&](const std::string& tmp) {
    hook_ran = true;
    EXPECT_EQ(tmp, path + ".tmp");
    expect_same(old_state, read_checkpoint(path));  // still the whole old file
    expect_same(new_state, read_checkpoint(tmp));   // the new one is complete before the rename
  });
  EXPECT_TRUE(hook_ran);
  expect_same(new_state, read_checkpoint(path));
  EXPECT_EQ(folder_entries(dir), std::vector<std::string>{"checkpoint.h5"});

  // Dying just before the rename: the old checkpoint survives, the temporary goes.
  EXPECT_THROW(write_checkpoint(path, old_state, [](const std::string&) { throw std::runtime_error("killed"); }),
               std::runtime_error);
  expect_same(new_state, read_checkpoint(path));
  EXPECT_EQ(folder_entries(dir), std::vector<std::string>{"checkpoint.h5"});
}

TEST(Checkpoint, InconsistentDataIsRefusedBeforeTouchingTheFile) {
  const ScopedDir scoped_dir("checkpoint_invalid");
  const std::string& dir = scoped_dir.path;
  const std::string path = dir + "/checkpoint.h5";
  write_checkpoint(path, sample_checkpoint(1));
  CheckpointData bad = sample_checkpoint(2);
  bad.shapes["particles/x"] = {5, 3};  // 15 != 12 values
  EXPECT_THROW(write_checkpoint(path, bad), std::invalid_argument);
  CheckpointData nested = sample_checkpoint(2);
  nested.real_arrays["particles"] = {1.0};  // would be both a dataset and a group
  EXPECT_THROW(write_checkpoint(path, nested), std::invalid_argument);
  CheckpointData both = sample_checkpoint(2);
  both.int_arrays["particles/x"] = {1};
  EXPECT_THROW(write_checkpoint(path, both), std::invalid_argument);
  expect_same(sample_checkpoint(1), read_checkpoint(path));
  EXPECT_EQ(folder_entries(dir), std::vector<std::string>{"checkpoint.h5"});
}

// ----------------------------------------------------------------- timeseries

TEST(Timeseries, HeaderValuesAndEmptyCellsForNaN) {
  const ScopedDir scoped_dir("timeseries");
  const std::string& dir = scoped_dir.path;
  const std::string path = dir + "/timeseries.csv";
  const double nan = std::numeric_limits<double>::quiet_NaN();
  {
    TimeseriesWriter w(path, {"step", "t", "tGphi", "n_clusters", "eta_r"}, false);
    EXPECT_EQ(read_file(path), "step,t,tGphi,n_clusters,eta_r\n");
    w.row({0, 0.0, 0.0, 5000, nan});
    EXPECT_EQ(read_file(path), "step,t,tGphi,n_clusters,eta_r\n0,0,0,5000,\n") << "rows reach the file at once";
    w.row({123456789012.0, 1.0 / 3.0, 2.5e-7, -3, 1.5});
    w.row({7, std::numeric_limits<double>::infinity(), 1e300, 0.1, nan});
    EXPECT_THROW(w.row({1, 2}), std::invalid_argument);
    w.flush();
  }
  EXPECT_EQ(read_file(path),
            "step,t,tGphi,n_clusters,eta_r\n"
            "0,0,0,5000,\n"
            "123456789012,0.3333333333,2.5e-07,-3,1.5\n"
            "7,inf,1e+300,0.1,\n");
}

TEST(Timeseries, ResumeKeepsRowsAndDropsATornLastLine) {
  const ScopedDir scoped_dir("timeseries_resume");
  const std::string& dir = scoped_dir.path;
  const std::string path = dir + "/timeseries.csv";
  {
    TimeseriesWriter w(path, {"step", "t"}, false);
    w.row({0, 0.5});
    w.row({10, 1.5});
  }
  { std::ofstream(path, std::ios::app) << "20,2."; }  // killed mid-row
  {
    TimeseriesWriter w(path, {"step", "t"}, true);
    w.row({20, 2.5});
  }
  EXPECT_EQ(read_file(path), "step,t\n0,0.5\n10,1.5\n20,2.5\n");
  EXPECT_THROW(TimeseriesWriter(path, {"step", "time"}, true), std::runtime_error);
  { TimeseriesWriter w(path, {"step", "t"}, false); }  // a new run starts over
  EXPECT_EQ(read_file(path), "step,t\n");
}

TEST(Timeseries, TruncateAfterStepDropsLaterAndTornRows) {
  const ScopedDir scoped_dir("timeseries_truncate");
  const std::string& dir = scoped_dir.path;
  const std::string path = dir + "/timeseries.csv";
  write_raw(path, "t,step,n_p\n0,0,1\n0.1,10,2\n0.2,20,\n0.3,30,4\n0.4,4");
  TimeseriesWriter::truncate_after_step(path, 20);
  EXPECT_EQ(read_file(path), "t,step,n_p\n0,0,1\n0.1,10,2\n0.2,20,\n");
  TimeseriesWriter::truncate_after_step(path, 9);
  EXPECT_EQ(read_file(path), "t,step,n_p\n0,0,1\n");
  EXPECT_EQ(folder_entries(dir), std::vector<std::string>{"timeseries.csv"});
}

// -------------------------------------------------------------- killed writer

namespace {

constexpr int kKillParticles = 3000, kKillCells = 8;

// The child: writes frames, rows and checkpoints as a run would, until killed.
[[noreturn]] void run_writer_until_killed(const std::string& dir) {
  try {
    SnapshotWriter snapshots(dir, 5e-6, kKillCells, false);
    TimeseriesWriter series(dir + "/timeseries.csv", {"step", "t", "value"}, false);
    for (int k = 0; k < 200; ++k) {
      const SnapshotFrame f = make_frame(k, kKillParticles, kKillCells);
      series.row({static_cast<double>(f.step), f.time, 0.5 * k});
      snapshots.append(f);
      write_checkpoint(dir + "/checkpoint.h5", sample_checkpoint(f.step));
    }
  } catch (...) {
    _exit(2);
  }
  _exit(0);
}

int listed_frames(const std::string& xdmf_path) {
  return count_substr(read_file(xdmf_path), "<Grid Name=\"particles_");
}

}  // namespace

TEST(KilledWriter, EveryFileInTheFolderStaysReadable) {
  const std::string py = python_with_h5py();
  constexpr int kTrials = 6;
  int killed_while_running = 0;
  for (int trial = 0; trial < kTrials; ++trial) {
    SCOPED_TRACE("trial " + std::to_string(trial));
    const ScopedDir scoped_dir("killed_" + std::to_string(trial));
    const std::string& dir = scoped_dir.path;
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) run_writer_until_killed(dir);

    // Let it get going (two frames listed), time one loop (frame + row +
    // checkpoint), then kill it at a different phase of the next loop in each
    // trial: inside the HDF5 append, the XDMF rename, the checkpoint, ...
    using Clock = std::chrono::steady_clock;
    auto wait_for_frames = [&](int frames) {
      const auto give_up = Clock::now() + std::chrono::seconds(20);
      while (Clock::now() < give_up && listed_frames(dir + "/snapshots.xdmf") < frames)
        std::this_thread::sleep_for(std::chrono::microseconds(100));
      return Clock::now();
    };
    const auto first = wait_for_frames(2);
    const auto loop = wait_for_frames(3) - first;
    std::this_thread::sleep_for(loop * trial / kTrials);
    ::kill(child, SIGKILL);
    int status = 0;
    ::waitpid(child, &status, 0);
    if (WIFSIGNALED(status)) ++killed_while_running;

    // snapshots.h5: opens, and every frame in it is complete and exact.
    int in_h5 = 0;
    {
      H5File file(dir + "/snapshots.h5");
      ASSERT_GE(file.id, 0) << "snapshots.h5 does not open after the kill";
      in_h5 = count_frames(file.id);
      for (int k = 0; k < in_h5; ++k) expect_frame(file.id, k, make_frame(k, kKillParticles, kKillCells));
    }
    // snapshots.xdmf: whole, and lists only frames the .h5 has.
    const std::string xdmf = read_file(dir + "/snapshots.xdmf");
    ASSERT_GE(xdmf.size(), 8u);
    EXPECT_EQ(xdmf.substr(xdmf.size() - 8), "</Xdmf>\n");
    const int listed = listed_frames(dir + "/snapshots.xdmf");
    EXPECT_GE(listed, 3);
    EXPECT_LE(listed, in_h5);
    EXPECT_GE(listed, in_h5 - 1);
    // checkpoint.h5: the last one completed, whole.
    const CheckpointData cp = read_checkpoint(dir + "/checkpoint.h5");
    expect_same(sample_checkpoint(cp.step), cp);
    // timeseries.csv: whole rows except at most a torn last line, gone after truncation.
    TimeseriesWriter::truncate_after_step(dir + "/timeseries.csv", cp.step);
    std::istringstream rows(read_file(dir + "/timeseries.csv"));
    std::string line;
    std::getline(rows, line);
    EXPECT_EQ(line, "step,t,value");
    int n_rows = 0;
    while (std::getline(rows, line)) {
      const SnapshotFrame f = make_frame(n_rows, 1, 0);
      EXPECT_EQ(line, TimeseriesWriter::format_value(static_cast<double>(f.step)) + "," +
                          TimeseriesWriter::format_value(f.time) + "," + TimeseriesWriter::format_value(0.5 * n_rows));
      ++n_rows;
    }
    EXPECT_EQ(n_rows, (cp.step - 17) / 1000 + 1) << "rows up to the checkpoint's frame";
    for (const auto& name : folder_entries(dir))
      EXPECT_TRUE(name == "snapshots.h5" || name == "snapshots.xdmf" || name == "timeseries.csv" ||
                  name == "checkpoint.h5" || name == "checkpoint.h5.tmp" || name.find(".snapshots.xdmf.tmp") == 0)
          << "unexpected file " << name;

    if (!py.empty() && trial % 3 == 2) {  // slow to start
      EXPECT_EQ(run_reader(py, dir, "--allow-unlisted"), 0);
    }

    // And the run resumes from there.
    SnapshotWriter resumed(dir, 5e-6, kKillCells, true);
    EXPECT_EQ(resumed.frames(), in_h5);
    resumed.drop_frames_after_step(cp.step);
    resumed.append(make_frame(resumed.frames(), kKillParticles, kKillCells));
    H5File file(dir + "/snapshots.h5");
    ASSERT_GE(file.id, 0);
    expect_frame(file.id, resumed.frames() - 1, make_frame(resumed.frames() - 1, kKillParticles, kKillCells));
  }
  EXPECT_EQ(killed_while_running, kTrials) << "the writer finished before the kill: make it write more";
}
