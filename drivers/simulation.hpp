#pragma once
// The `coagflow run` job: builds the particles, walls and (two-way) fluid
// from a scene, runs the time loop (particle sub-steps inside fluid steps),
// computes the diagnostics at their cadence and writes the run folder.
// The loop is here (simulation.cpp), what it writes in
// simulation_outputs.cpp, the checkpoint in simulation_checkpoint.cpp, the
// schedule it follows in run_schedule.hpp and the fluid in
// two_way_coupling.hpp.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/contacts.hpp"
#include "core/particles.hpp"
#include "core/scene/scene.hpp"
#include "drivers/bulk_stress.hpp"
#include "drivers/characteristic_times.hpp"
#include "drivers/event_tracker.hpp"
#include "drivers/momentum_balance.hpp"
#include "drivers/run_schedule.hpp"
#include "drivers/time_stepper.hpp"
#include "drivers/two_way_coupling.hpp"
#include "kernels/laws/interaction_params.hpp"

namespace coagflow {
namespace io { class SnapshotWriter; class TimeseriesWriter; struct CheckpointData; }

// The time series' columns, in file order (docs/outputs.md).
const std::vector<std::string>& timeseries_columns();

struct RunOptions {
  std::string run_dir;
  bool force = false;     // allow writing into an existing run folder
  bool resume = false;    // continue from run_dir/checkpoint.h5
  bool progress = true;   // progress line on a terminal
};

// Characteristic times and running statistics, kept in the checkpoint.
struct RunStatistics {
  CharacteristicTimes times;
  double next_output_t = 0, next_snapshot_t = 0;
  long long start_step = 0;  // step the run (or its resume) started at
  double eta_force_sum = 0;  // sum of upper-wall x-forces since the last output row
  long long eta_samples = 0;
  BulkStressWindow stress;   // the bulk stress since the last output row
  MomentumBalance momentum;  // the run's x-momentum balance (two-way)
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
  void output_row(double steps_per_s);
  // Reorders every per-particle array into spatial (cell) order and rebuilds
  // the neighbour list; run at the start of every step whose absolute index
  // is a multiple of time.sort_every, so a resumed run sorts where the
  // uninterrupted one did.
  void sort_particles();
  long long particle_sorts() const { return sorts_; }
  double time() const { return static_cast<double>(stepper_->steps()) * scene_.time.dt; }
  // The dimensionless time of the outputs (drivers/run_schedule.hpp: t G phi, or t over the time unit without shear).
  double tGphi() const { return time() * time_unit(scene_).rate; }

 private:
  void setup_particles();
  // The run folder: cleared for a new run, scene.toml written, the writers
  // opened, the log started.
  void open_run_folder(const RunSchedule& schedule);
  // Advances to the loop's next event without a fluid: one batch of steps
  // the explicit integrator fuses (TimeStepper::advance).
  void advance_batch(const RunSchedule& schedule);
  // Advances one fluid step: its particle steps with the fluid frozen, then
  // the fluid with their averaged drag.
  void advance_fluid_step(const RunSchedule& schedule);
  // The progress line on a terminal.
  void print_progress(const RunSchedule& schedule, double elapsed_s) const;
  // One sample of the upper wall's x-force (particles and fluid), for eta_r_window.
  void sample_wall_force(double force_x);
  // After a particle step: n_p (and with the adhesive lower wall n_w)
  // against the thresholds of t_c and t_f, every output.crossing_check_steps
  // steps while a time is still open; the cluster events every
  // output.events_check_steps steps.
  void after_step_diagnostics();
  void write_snapshot();
  void write_checkpoint();
  void restore_checkpoint();
  void write_summary(double wall_time_s, const std::string& status);
  void log(const std::string& line);
  void kill_if_asked() const;

  Scene scene_;
  RunOptions opt_;
  double L_ = 0;
  Particles P_;
  ContactStore C_;
  InteractionParams ip_;
  std::unique_ptr<TimeStepper> stepper_;
  std::unique_ptr<TwoWayCoupling> fluid_;  // two-way only
  FlowAtParticles flow_;
  IntView labels_, wall_attached_;
  IntView cluster_scratch_;  // per-particle scratch of after_step_diagnostics
  std::unique_ptr<EventTracker> events_;  // events.csv; null when output.events_check_steps = 0
  std::unique_ptr<io::SnapshotWriter> snapshots_;
  std::unique_ptr<io::TimeseriesWriter> series_;
  RunStatistics stats_;
  std::vector<std::vector<double>> rows_;  // time series kept for the summary
  StepStats last_;
  std::string log_text_;
  long long sorts_ = 0;  // spatial sorts done by this process
  // Fault injection for the restart tests: the process kills itself with
  // SIGKILL once a step at or past this one is done (environment variable
  // COAGFLOW_TEST_KILL_AT_STEP; -1: never).
  long long kill_at_step_ = -1;
};

}  // namespace coagflow
