#pragma once
// The `coagflow run` job: builds the particles, walls and (two-way) fluid
// from a scene, runs the time loop (particle sub-steps inside fluid steps),
// computes the diagnostics at their cadence and writes the run folder.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/contacts.hpp"
#include "core/particles.hpp"
#include "core/scene.hpp"
#include "core/time_stepper.hpp"
#include "kernels/interaction_params.hpp"

namespace coagflow {
namespace fluid { class FluidSolver; }
namespace io { class SnapshotWriter; class TimeseriesWriter; struct CheckpointData; }

struct RunOptions {
  std::string run_dir;
  bool force = false;     // allow writing into an existing run folder
  bool resume = false;    // continue from run_dir/checkpoint.h5
  bool progress = true;   // progress line on a terminal
};

// Characteristic times and running statistics, kept in the checkpoint.
struct RunStatistics {
  double t_c_third = -1, t_c_hundredth = -1, t_f_third = -1, t_f_hundredth = -1;  // s; -1 = not reached
  double next_output_t = 0, next_snapshot_t = 0;
  long long start_step = 0;  // step the run (or its resume) started at
  double eta_force_sum = 0;  // sum of upper-wall x-forces since the last output row
  long long eta_samples = 0;
};

class Simulation {
 public:
  Simulation(const Scene& scene, RunOptions opt);
  ~Simulation();
  // Runs to the end; returns the process exit code (0 ok, 3 stopped by the guard).
  int run();

  // For tests and tools.
  Particles& particles() { return P_; }
  ContactStore& contacts() { return C_; }
  const InteractionParams& interactions() const { return ip_; }
  double box() const { return L_; }

  // Public only because CUDA extended lambdas (KOKKOS_LAMBDA) may not live
  // in private or protected member functions; not an API.
  void setup_particles();
  void setup_fluid();
  void restore_checkpoint();
  void write_checkpoint();
  void output_row(double steps_per_s);
  void write_snapshot();
  void write_summary(double wall_time_s, const std::string& status);
  void log(const std::string& line);
  void update_flow_at_particles();
  // Reorders every per-particle array into spatial (cell) order and rebuilds
  // the neighbour list; run at the start of every step whose absolute index
  // is a multiple of time.sort_every, so a resumed run sorts where the
  // uninterrupted one did.
  void sort_particles();
  long long particle_sorts() const { return sorts_; }
  double time() const { return static_cast<double>(stepper_->steps()) * scene_.time.dt; }
  double tGphi() const { return time() * scene_.flow.shear_rate * scene_.scene.volume_fraction; }

 private:

  Scene scene_;
  RunOptions opt_;
  double L_ = 0;
  Particles P_;
  ContactStore C_;
  InteractionParams ip_;
  std::unique_ptr<TimeStepper> stepper_;
  std::unique_ptr<fluid::FluidSolver> fluid_;
  FlowAtParticles flow_;
  VecView drag_sum_;  // drag summed over the sub-steps of a fluid step (two-way)
  VecView drag_now_;  // drag of the current sub-step
  IntView labels_, wall_attached_;
  std::unique_ptr<io::SnapshotWriter> snapshots_;
  std::unique_ptr<io::TimeseriesWriter> series_;
  RunStatistics stats_;
  std::vector<std::vector<double>> rows_;  // time series kept for the summary
  StepStats last_;
  double last_eta_r_ = 0;
  std::string log_text_;
  long long sorts_ = 0;  // spatial sorts done by this process
  // Fault injection for the restart tests: the process kills itself with
  // SIGKILL once a step at or past this one is done (environment variable
  // COAGFLOW_TEST_KILL_AT_STEP; -1: never).
  long long kill_at_step_ = -1;
  void kill_if_asked() const;
};

}  // namespace coagflow
