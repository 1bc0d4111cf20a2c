#pragma once
// snapshots.h5 + snapshots.xdmf: the particle (and fluid) state at the
// snapshot cadence, for scripts (HDF5) and for ParaView (XDMF).
//
// HDF5 layout (the contract in docs/outputs.md):
//   root attributes  box (L, m), cells (fluid cells per side, 0 = no fluid),
//                    format_version (1)
//   /snapshots/<6-digit index>  attributes time (s), tGphi, step
//     particles/position, velocity, angular_velocity  (N x 3, float64)
//     particles/radius (N, float64), cluster_id (N, int32), wall_attached (N, int32 0/1)
//     fluid/velocity (nx x ny x nz x 3), fluid/pressure, fluid/volume_fraction
//                    (nx x ny x nz), float64, cell centres; only when cells > 0
//   /grid/cell_centres (nx x ny x nz x 3)  added: the cell-centre coordinates,
//                    the XDMF geometry of the fluid (written once)
//   /grid/polyvertex_<N> (N, int32 0..N-1)  added: the XDMF connectivity of
//                    the particles, one per particle count that occurs
// Fluid arrays are indexed [i][j][k] with i along x, j along y, k along z
// (k fastest), so f["fluid/velocity"][i, j, k, 0] is u_x at cell (i, j, k).
//
// XDMF and array order: for 3DCoRectMesh/3DRectMesh ParaView reads the
// Dimensions as (z, y, x), i.e. it takes the fastest array index for x. Our
// fastest index is z, so a CoRectMesh would show the fluid mirrored through
// the x = z plane. Instead of storing the arrays in the opposite (z, y, x)
// order, which would break the [i][j][k] = (x, y, z) reading above, the
// fluid grid is a 3DSMesh whose points are the explicit cell centres
// (/grid/cell_centres, in the same order as the data): every value then sits
// at its true position whichever index order a reader assumes. (Cells of that
// structured grid are left-handed in index space; renders, slices, glyphs and
// contours do not care.) Particles are a Polyvertex grid with interleaved XYZ
// geometry (VTK/ParaView and VisIt read that; they mishandle VXVYVZ for
// points). Particles and fluid are two temporal collections with the same
// Time values (time in s), so ParaView shows them as two blocks. Checked
// with ParaView 5.11 (XDMF Reader and both Xdmf3 readers): every particle
// value and every fluid value lands at its own position, all time steps.
//
// What a kill leaves: each append() opens the file, writes one frame with
// HDF5's metadata held in memory (no cache evictions), and closes it, which
// writes the metadata. Until that close the file on disk is the file after
// the previous frame (raw data go to unreferenced space past it), so a run
// killed while writing a frame leaves a readable file with all earlier frames
// (tests/test_io.cpp kills a writer to check this). The XDMF is replaced
// atomically only after the close, so it never lists a frame that is not
// complete in the .h5. HDF5 1.10 has no journal, so a kill inside the close
// itself (about a millisecond per frame) can still damage the file; on
// resume, frames that do not read back are dropped, and a file that does not
// open at all is moved aside (notice() says so) and a new one started.
// Appending (rather than rewriting the whole file per frame under a temporary
// name) keeps the cost per frame proportional to the frame, not to the run.
// The writer never locks the file, so ParaView or h5py may read it during a run.
#include <string>
#include <vector>

namespace coagflow::io {

struct SnapshotFrame {
  double time = 0, tGphi = 0;
  long long step = 0;
  int n = 0;                                                 // particles
  std::vector<double> position, velocity, angular_velocity;  // n*3, row-major
  std::vector<double> radius;                                // n
  std::vector<int> cluster_id, wall_attached;                // n
  int cells = 0;                                             // fluid cells per side (0 = no fluid fields)
  // cells^3 * 3, index ((i*c + j)*c + k)*3 + comp, i along x, j along y, k along z
  std::vector<double> fluid_velocity;
  std::vector<double> fluid_pressure, fluid_volume_fraction;  // cells^3, index (i*c + j)*c + k
};

class SnapshotWriter {
 public:
  // resume == false: a new run_dir/snapshots.h5 (an old one is replaced).
  // resume == true: continues an existing file (frame indices go on; frames
  // that do not read back are dropped); box_L and cells must match it. No file
  // yet: starts one. Either way snapshots.xdmf is rewritten to list the frames.
  SnapshotWriter(const std::string& run_dir, double box_L, int cells, bool resume);
  ~SnapshotWriter() = default;  // nothing is held open between frames
  SnapshotWriter(const SnapshotWriter&) = delete;
  SnapshotWriter& operator=(const SnapshotWriter&) = delete;

  // Writes frame number frames() and then the XDMF. Throws
  // std::invalid_argument for inconsistent sizes before writing anything.
  void append(const SnapshotFrame& f);
  int frames() const { return static_cast<int>(frames_.size()); }

  // For resume: removes the frames with step > `step` (written after the
  // checkpoint the run resumes from, so they will be written again). Returns
  // how many were removed. (HDF5 does not give their space back.)
  int drop_frames_after_step(long long step);

  // A note for the log when resume had to repair something ("" otherwise).
  const std::string& notice() const { return notice_; }

  std::string h5_path() const { return run_dir_ + "/snapshots.h5"; }
  std::string xdmf_path() const { return run_dir_ + "/snapshots.xdmf"; }

  // The XDMF text for a list of frames (exposed for tests).
  struct FrameInfo {
    int index;
    double time;
    int n;
  };
  static std::string xdmf_text(const std::string& h5_name, const std::vector<FrameInfo>& frames, int cells);
  static std::string frame_name(int index);  // "000042"

 private:
  void create_file();
  void reopen_file();
  void write_xdmf() const;

  std::string run_dir_;
  double box_L_;
  int cells_;
  std::vector<FrameInfo> frames_;
  std::string notice_;
};

}  // namespace coagflow::io
