#include "drivers/simulation.hpp"

#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdlib>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <sstream>

#include "core/derived.hpp"
#include "core/placement.hpp"
#include "core/scene/scene_io.hpp"
#include "core/spatial_sort.hpp"
#include "drivers/atomic_file.hpp"
#include "drivers/positions_file.hpp"
#include "drivers/snapshot_writer.hpp"
#include "drivers/timeseries_writer.hpp"
#include "drivers/version.hpp"
#include "fluid/navier_stokes.hpp"
#include "kernels/contact_seeding.hpp"
#include "kernels/interaction_setup.hpp"
#include "kernels/particle_stress.hpp"
#include "kernels/stability_ratio.hpp"
#include "kernels/step_resolution.hpp"

namespace fs = std::filesystem;

namespace coagflow {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
using Clock = std::chrono::steady_clock;
double seconds_between(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

}  // namespace

Simulation::Simulation(const Scene& scene, RunOptions opt) : scene_(scene), opt_(std::move(opt)) {
  L_ = box_length(scene_);
  if (opt_.run_dir.empty()) throw std::invalid_argument("no run folder given");
  if (!opt_.resume) {
    if (fs::exists(opt_.run_dir) && !fs::is_empty(opt_.run_dir) && !opt_.force)
      throw std::invalid_argument("run folder '" + opt_.run_dir +
                                  "' exists and is not empty: choose another with -o, or pass --force to overwrite it");
  }
  setup_particles();
  ip_ = make_interaction_params(scene_, L_, scene_.particles.radius);
  check_neighbour_reach(scene_, ip_);
  StepperOptions so;
  so.integrator = scene_.time.integrator == "explicit"         ? Integrator::Explicit
                  : scene_.time.integrator == "implicit-stiff" ? Integrator::ImplicitStiff
                                                               : Integrator::Implicit;
  so.dt = scene_.time.dt;
  so.skin = scene_.time.skin * scene_.particles.radius;
  so.rebuild_every = scene_.time.rebuild_every;
  so.max_overlap = scene_.time.max_overlap;
  so.speed_limit = std::max(100.0 * scene_.flow.shear_rate * L_, 10.0);
  so.implicit_tolerance = scene_.time.implicit_tolerance;
  so.implicit_iterations = scene_.time.implicit_iterations;
  stepper_ = std::make_unique<TimeStepper>(P_, C_, ip_, so);
  if (const char* kill = std::getenv("COAGFLOW_TEST_KILL_AT_STEP")) kill_at_step_ = std::atoll(kill);
  labels_ = IntView("coagflow::cluster_label", P_.n);
  wall_attached_ = IntView("coagflow::wall_attached", P_.n);
  cluster_scratch_ = IntView("coagflow::cluster_scratch", P_.n);
  if (scene_.output.events_check_steps > 0) events_ = std::make_unique<EventTracker>(P_.n);
  flow_.prescribed = true;
  flow_.shear_rate = scene_.flow.shear_rate;
  if (scene_.flow.coupling == "two-way") {
    fluid_ = std::make_unique<TwoWayCoupling>(scene_, L_, P_, flow_);
    if (fluid_->pressure_force().extent(0) > 0) stepper_->set_external_force(fluid_->pressure_force());
  }
  if (opt_.resume) {
    restore_checkpoint();
  } else {
    // A prepared aggregate (positions file) starts with its touching pairs,
    // and the particles touching the adhesive wall, bonded.
    if (!scene_.scene.positions.empty()) {
      seed_contacts(P_, stepper_->neighbors(), C_, ip_);
      seed_wall_contacts(P_, C_, ip_);
    }
  }
}

Simulation::~Simulation() = default;

void Simulation::setup_particles() {
  const auto& sc = scene_.scene;
  const double R = scene_.particles.radius;
  HostConfiguration cfg;
  if (!sc.positions.empty()) {
    cfg = read_positions_csv(sc.positions, R);
    const std::string bad = validate_configuration(cfg, L_, 0.01);
    if (!bad.empty()) throw std::invalid_argument(sc.positions + ": " + bad + " (box L = " + std::to_string(L_) + " m)");
  } else {
    PlacementRequest req;
    req.n = sc.n_particles;
    req.L = L_;
    req.radius = R;
    req.radius_spread = sc.radius_spread;
    req.min_gap = sc.min_gap * R;
    req.seed = static_cast<std::uint64_t>(sc.seed);
    cfg = random_placement(req);
  }
  const int n = cfg.size();
  scene_.scene.n_particles = n;
  P_ = Particles(n);
  C_ = ContactStore(n);
  auto x = Kokkos::create_mirror_view(P_.x);
  auto v = Kokkos::create_mirror_view(P_.v);
  auto om = Kokkos::create_mirror_view(P_.omega);
  auto rad = Kokkos::create_mirror_view(P_.radius);
  auto m = Kokkos::create_mirror_view(P_.mass);
  auto I = Kokkos::create_mirror_view(P_.inertia);
  auto id = Kokkos::create_mirror_view(P_.id);
  const double G = scene_.flow.shear_rate, rho = scene_.particles.density;
  for (int i = 0; i < n; ++i) {
    for (int d = 0; d < 3; ++d) x(i, d) = cfg.x[3 * i + d];
    // Initial velocities: the local fluid velocity and half its vorticity.
    const double vx = cfg.has_velocity ? cfg.v[3 * i] : G * cfg.x[3 * i + 1];
    v(i, 0) = vx;
    v(i, 1) = cfg.has_velocity ? cfg.v[3 * i + 1] : 0.0;
    v(i, 2) = cfg.has_velocity ? cfg.v[3 * i + 2] : 0.0;
    om(i, 0) = 0;
    om(i, 1) = 0;
    om(i, 2) = -0.5 * G;
    rad(i) = cfg.radius[i];
    m(i) = sphere_mass(rad(i), rho);
    I(i) = sphere_inertia(rad(i), m(i));
    id(i) = i;
  }
  Kokkos::deep_copy(P_.x, x);
  Kokkos::deep_copy(P_.v, v);
  Kokkos::deep_copy(P_.omega, om);
  Kokkos::deep_copy(P_.radius, rad);
  Kokkos::deep_copy(P_.mass, m);
  Kokkos::deep_copy(P_.inertia, I);
  Kokkos::deep_copy(P_.id, id);
}

void Simulation::sort_particles() {
  // Cells of the neighbour reach: a particle's neighbours lie in its own and
  // the adjacent cells, which Morton order keeps close in memory.
  const NeighborList& nl = stepper_->neighbors();
  const IntView perm = spatial_sort_permutation(P_, Box{Real(L_)}, nl.cutoff + nl.skin, CellOrder::Morton);
  apply_permutation(P_, C_, perm);
  // Every other per-particle array the run keeps between steps. The fluid
  // solver keeps only grid fields; the cluster labels are recomputed before
  // each use but follow along so they never refer to stale indices.
  if (fluid_) fluid_->permute(perm);
  permute_rows(flow_.u, perm);
  permute_rows(flow_.vorticity, perm);
  permute_rows(labels_, perm);
  permute_rows(wall_attached_, perm);
  permute_rows(stepper_->external_force(), perm);
  stepper_->rebuild_neighbors();
  ++sorts_;
}

void Simulation::kill_if_asked() const {
  if (kill_at_step_ >= 0 && stepper_->steps() >= kill_at_step_) std::raise(SIGKILL);
}

void Simulation::open_run_folder(const RunSchedule& schedule) {
  const std::string dir = opt_.run_dir;
  fs::create_directories(dir);
  if (!opt_.resume) {
    for (const char* f : {"timeseries.csv", "events.csv", "summary.json", "snapshots.h5", "snapshots.xdmf", "checkpoint.h5",
                          "log.txt"})
      fs::remove(dir + "/" + f);
  }
  // Written on resume too: `resume --set` may have extended the run.
  io::write_text_atomic(dir + "/scene.toml", scene_to_toml(scene_));
  series_ = std::make_unique<io::TimeseriesWriter>(dir + "/timeseries.csv", timeseries_columns(), opt_.resume);
  snapshots_ = std::make_unique<io::SnapshotWriter>(dir, L_, fluid_ ? fluid_->solver().cells() : 0, opt_.resume);
  if (opt_.resume) snapshots_->drop_frames_after_step(stepper_->steps());
  if (events_) {
    events_->open(dir + "/events.csv", opt_.resume, stepper_->steps());
    if (!opt_.resume) events_->check(P_, C_, stepper_->steps(), time(), tGphi());  // the clusters at the start
  }
  std::ostringstream head;
  head << "coagflow " << version_string() << " (" << git_revision() << "), backend " << ExecSpace::name()
       << ", precision " << kPrecisionName << "\n"
       << "N = " << P_.n << ", L = " << L_ << " m, dt = " << schedule.dt << " s, end step " << schedule.end_step
       << ", integrator " << scene_.time.integrator << ", coupling " << scene_.flow.coupling;
  if (fluid_)
    head << " (" << fluid_->solver().cells() << "^3 cells, " << schedule.substeps << " particle steps per fluid step)";
  head << "\nh0 = " << ip_.pair.h0 << " m, DLVO cut-off gap = " << ip_.pair.dlvo_cutoff_gap << " m, pair reach = "
       << ip_.pair_reach_gap << " m, neighbour pairs = " << stepper_->neighbors().total_pairs() / 2
       << ", spatial sort " << (scene_.time.sort_every > 0 ? "every " + std::to_string(scene_.time.sort_every) + " steps" : "off");
  log(head.str() + (opt_.resume ? "\nresumed at step " + std::to_string(stepper_->steps()) : ""));
  const DerivedScales scales = derive_scales(scene_);
  std::vector<std::string> warnings = scene_warnings(scene_, scales);
  if (std::string w = crowding_warning(ip_, scene_.particles.radius, scales.volume_fraction); !w.empty())
    warnings.push_back(std::move(w));
  if (std::string w = shear_step_warning(scene_, ip_); !w.empty()) warnings.push_back(std::move(w));
  for (const std::string& warning : warnings) {
    log(warning);
    std::fprintf(stderr, "coagflow: %s\n", warning.c_str());
  }
}

void Simulation::sample_wall_force(double force_x) {
  stats_.eta_force_sum += force_x;
  ++stats_.eta_samples;
}

void Simulation::advance_batch(const RunSchedule& schedule) {
  // The flow is fixed, so every step up to the loop's next event can run as
  // one batch. At most ~4e6 particle-steps a batch, so the checkpoint and
  // progress clocks are still read often.
  const long long s0 = stepper_->steps();
  const long long cap = std::max<long long>(1, std::min<long long>(256, 4000000LL / std::max(1, P_.n)));
  const long long k = schedule.quiet_batch(s0, stats_.next_output_t, stats_.next_snapshot_t, cap);
  if (schedule.sort_due(s0)) sort_particles();
  stepper_->advance(static_cast<int>(k), flow_, [&](const StepStats& st) {
    last_ = st;
    sample_wall_force(st.upper_wall_force_x);
    after_step_diagnostics();
  });
  kill_if_asked();
}

void Simulation::advance_fluid_step(const RunSchedule& schedule) {
  for (int k = 0; k < schedule.substeps; ++k) {
    if (schedule.sort_due(stepper_->steps())) sort_particles();
    fluid_->interpolate(P_, flow_);
    last_ = stepper_->step(flow_);
    after_step_diagnostics();
    kill_if_asked();
    // Reaction on the fluid: the drag at the end-of-step velocity, averaged over the sub-steps.
    const FluidForceSums fluid_forces = fluid_->add_step_drag(P_, ip_.viscosity, flow_);
    stats_.stress.add_particle_step(last_.upper_wall_force_x, fluid_forces.moment_x);
    stats_.momentum.add_particle_step(schedule.dt, last_.upper_wall_force_x, last_.lower_wall_force_x,
                                      fluid_forces.pressure_x);
    if (schedule.finished(stepper_->steps())) break;
  }
  fluid_->step_fluid(P_, schedule.substeps, schedule.fluid_dt);
  const fluid::FluidSolver& fs = fluid_->solver();
  sample_wall_force(fs.top_wall_force_x() + last_.upper_wall_force_x);
  stats_.momentum.add_fluid_step(schedule.fluid_dt, fs.top_wall_force_x(), fs.bottom_wall_force_x(), fs.bulk_force_x());
  const fluid::BoxShearStress box = fs.box_shear_stress();
  stats_.stress.add_fluid_step(box.viscous + box.reynolds, fs.stresslet_xy_sum(P_), stepper_->pair_virial_diagonal(),
                               kinetic_diagonal(P_, flow_));
}

void Simulation::print_progress(const RunSchedule& schedule, double elapsed_s) const {
  const long long s = stepper_->steps();
  const double sps = elapsed_s > 0 ? (s - stats_.start_step) / elapsed_s : 0;
  const double eta = sps > 0 && schedule.end_step >= 0 ? (schedule.end_step - s) / sps : 0;
  auto last_column = [&](int c) { return rows_.empty() ? std::string("-") : std::to_string((long long)rows_.back()[c]); };
  std::fprintf(stderr, "\r t = %.3e s  tGphi = %.4f  %.3g steps/s  ETA %.0f s  clusters %s  wall-attached %s   ", time(),
               tGphi(), sps, eta, last_column(3).c_str(), last_column(5).c_str());
}

int Simulation::run() {
  const RunSchedule schedule = RunSchedule::for_scene(scene_, fluid_ != nullptr);
  const double dt = schedule.dt;
  open_run_folder(schedule);
  if (!opt_.resume) {
    stats_.next_output_t = 0;
    stats_.next_snapshot_t = 0;
  }
  const bool tty = opt_.progress && scene_.output.progress && isatty(fileno(stderr));
  const auto wall0 = Clock::now();
  auto last_ckpt = wall0, last_row_wall = wall0, last_progress = wall0;
  long long last_row_step = stepper_->steps();
  int status = 0;
  std::string status_text = "finished";
  try {
    for (;;) {
      const long long s = stepper_->steps();
      if (schedule.reached(s, stats_.next_output_t)) {
        const auto now = Clock::now();
        const double wall = seconds_between(last_row_wall, now);
        output_row(wall > 0 && s > last_row_step ? (s - last_row_step) / wall : kNaN);
        last_row_wall = now;
        last_row_step = s;
        stats_.next_output_t += schedule.output_dt;
      }
      if (schedule.reached(s, stats_.next_snapshot_t)) {
        write_snapshot();
        stats_.next_snapshot_t += schedule.snapshot_dt;
      }
      if (schedule.finished(s)) break;
      const auto now = Clock::now();
      if (seconds_between(last_ckpt, now) > scene_.output.checkpoint_interval_s) {
        write_checkpoint();
        last_ckpt = now;
      }
      if (tty && seconds_between(last_progress, now) > 0.5) {
        print_progress(schedule, seconds_between(wall0, now));
        last_progress = now;
      }
      if (fluid_)
        advance_fluid_step(schedule);
      else
        advance_batch(schedule);
    }
  } catch (const InstabilityError& e) {
    status = 3;
    status_text = std::string("stopped by the stability guard: ") + e.what();
    log(status_text);
    if (tty) std::fprintf(stderr, "\n");
    // Only a checkpoint this run wrote is there (a new run removes old ones).
    const std::string ckpt = opt_.run_dir + "/checkpoint.h5";
    const std::string kept = fs::exists(ckpt) ? "the last good checkpoint is kept in " + ckpt
                                              : "no checkpoint was written before it (one is written every "
                                                "output.checkpoint_interval_s of wall-clock time)";
    std::fprintf(stderr, "coagflow: %s\ncoagflow: %s\n", e.what(), kept.c_str());
  }
  if (tty) std::fprintf(stderr, "\n");
  const double wall_time = seconds_between(wall0, Clock::now());
  if (status == 0) {
    if (rows_.empty() || rows_.back()[0] != stepper_->steps()) output_row(kNaN);
    if (snapshots_->frames() == 0 || stats_.next_snapshot_t - schedule.snapshot_dt < time() - 0.5 * dt) write_snapshot();
    write_checkpoint();
  }
  series_->flush();
  write_summary(wall_time, status_text);
  log(status_text + " after " + std::to_string(stepper_->steps()) + " steps, " + std::to_string(wall_time) + " s");
  return status;
}

}  // namespace coagflow
