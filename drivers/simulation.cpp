#include "drivers/simulation.hpp"

#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdlib>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/cluster_stats.hpp"
#include "core/derived.hpp"
#include "core/placement.hpp"
#include "core/scene_io.hpp"
#include "core/spatial_sort.hpp"
#include "drivers/atomic_file.hpp"
#include "drivers/checkpoint.hpp"
#include "drivers/fluid_setup.hpp"
#include "drivers/scene_json.hpp"
#include "drivers/snapshot_writer.hpp"
#include "drivers/timeseries_writer.hpp"
#include "drivers/version.hpp"
#include "fluid/grid.hpp"
#include "fluid/navier_stokes.hpp"
#include "kernels/interaction_setup.hpp"
#include "kernels/contact_seeding.hpp"

namespace fs = std::filesystem;

namespace coagflow {
namespace {

const std::vector<std::string> kColumns = {
    "step", "t", "tGphi", "n_clusters", "n_p", "n_w", "Rg_z", "Rg_n", "largest_cluster", "eta_r",
    "kinetic_energy", "max_overlap", "steps_per_s", "eta_r_window", "max_speed", "neighbor_rebuilds",
    "n_percolating", "fractal_dimension", "asphericity", "wall_contacts", "cg_iterations"};
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

template <class View>
std::vector<double> host_vector(const View& v) {
  auto h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), v);
  std::vector<double> out(h.size());
  for (size_t i = 0; i < h.size(); ++i) out[i] = static_cast<double>(h.data()[i]);
  return out;
}
template <class View>
void set_from_vector(const View& v, const std::vector<double>& src) {
  auto h = Kokkos::create_mirror_view(v);
  if (src.size() != h.size()) throw std::runtime_error("checkpoint array has the wrong size");
  for (size_t i = 0; i < h.size(); ++i) h.data()[i] = static_cast<typename View::value_type>(src[i]);
  Kokkos::deep_copy(v, h);
}
std::string backend_name() { return ExecSpace::name(); }
std::string seconds_text(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g s", s);
  return buf;
}

// Per-particle rows (`components` values each) moved from index order to
// particle-id order: out[id(i)] = in[i]. Outputs are written in id order so
// that frames stay comparable whatever order the particles are stored in.
template <class T, class IdMirror>
std::vector<T> in_id_order(const std::vector<T>& in, const IdMirror& id, int components) {
  std::vector<T> out(in.size());
  for (size_t i = 0; i < id.extent(0); ++i)
    for (int c = 0; c < components; ++c) out[components * size_t(id(i)) + c] = in[components * i + c];
  return out;
}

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
  so.integrator = scene_.time.integrator == "explicit" ? Integrator::Explicit : Integrator::Implicit;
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
  flow_.prescribed = true;
  flow_.shear_rate = scene_.flow.shear_rate;
  setup_fluid();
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

void Simulation::setup_fluid() {
  if (scene_.flow.coupling != "two-way") return;
  fluid_ = std::make_unique<fluid::FluidSolver>(fluid_params_for_scene(scene_, L_));
  fluid_->set_linear_profile();
  fluid_->deposit_volume_fraction(P_);
  flow_.prescribed = false;
  flow_.u = VecView("coagflow::u_fluid_at_particles", P_.n);
  flow_.vorticity = VecView("coagflow::vorticity_at_particles", P_.n);
  drag_sum_ = VecView("coagflow::drag_sum", P_.n);
  drag_now_ = VecView("coagflow::drag_now", P_.n);
  update_flow_at_particles();
}

void Simulation::update_flow_at_particles() {
  if (fluid_) fluid_->interpolate(P_, flow_.u, flow_.vorticity);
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
  permute_rows(drag_sum_, perm);
  permute_rows(drag_now_, perm);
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

void Simulation::log(const std::string& line) {
  log_text_ += line + "\n";
  if (!opt_.run_dir.empty() && fs::exists(opt_.run_dir)) io::write_text_atomic(opt_.run_dir + "/log.txt", log_text_);
}

int Simulation::run() {
  fs::create_directories(opt_.run_dir);
  const std::string dir = opt_.run_dir;
  if (!opt_.resume) {
    for (const char* f : {"timeseries.csv", "summary.json", "snapshots.h5", "snapshots.xdmf", "checkpoint.h5", "log.txt"})
      fs::remove(dir + "/" + f);
  }
  // Written on resume too: `resume --set` may have extended the run.
  io::write_text_atomic(dir + "/scene.toml", scene_to_toml(scene_));
  const double G = scene_.flow.shear_rate, phi = scene_.scene.volume_fraction, dt = scene_.time.dt;
  double end_t = std::numeric_limits<double>::infinity();
  if (scene_.time.end_time > 0) end_t = scene_.time.end_time;
  if (scene_.time.end_tGphi > 0 && G * phi > 0) end_t = std::min(end_t, scene_.time.end_tGphi / (G * phi));
  long long end_step = std::isfinite(end_t) ? static_cast<long long>(std::llround(end_t / dt)) : -1;
  if (scene_.time.max_steps > 0) end_step = end_step < 0 ? scene_.time.max_steps : std::min(end_step, scene_.time.max_steps);
  // Output cadences are in t*G*phi; without shear they fall back to seconds of 1/G = 1 (steps).
  const double tgp = G * phi > 0 ? G * phi : 1.0 / (dt * 1000);
  const double out_dt = scene_.output.interval_tGphi / tgp, snap_dt = scene_.output.snapshot_interval_tGphi / tgp;
  const int substeps = fluid_ ? std::max(1, static_cast<int>(std::llround(1.0 / (scene_.time.fluid_steps_per_shear_time * G) / dt))) : 1;
  const double dt_fluid = substeps * dt;

  series_ = std::make_unique<io::TimeseriesWriter>(dir + "/timeseries.csv", kColumns, opt_.resume);
  snapshots_ = std::make_unique<io::SnapshotWriter>(dir, L_, fluid_ ? fluid_->cells() : 0, opt_.resume);
  if (opt_.resume) snapshots_->drop_frames_after_step(stepper_->steps());
  std::ostringstream head;
  head << "coagflow " << version_string() << " (" << git_revision() << "), backend " << backend_name() << ", precision "
       << kPrecisionName << "\n"
       << "N = " << P_.n << ", L = " << L_ << " m, dt = " << dt << " s, end step " << end_step << ", integrator "
       << scene_.time.integrator << ", coupling " << scene_.flow.coupling;
  if (fluid_) head << " (" << fluid_->cells() << "^3 cells, " << substeps << " particle steps per fluid step)";
  head << "\nh0 = " << ip_.pair.h0 << " m, DLVO cut-off gap = " << ip_.pair.dlvo_cutoff_gap << " m, pair reach = "
       << ip_.pair_reach_gap << " m, neighbour pairs = " << stepper_->neighbors().total_pairs() / 2
       << ", spatial sort " << (scene_.time.sort_every > 0 ? "every " + std::to_string(scene_.time.sort_every) + " steps" : "off");
  log(head.str() + (opt_.resume ? "\nresumed at step " + std::to_string(stepper_->steps()) : ""));
  for (const std::string& warning : scene_warnings(scene_, derive_scales(scene_))) {
    log(warning);
    std::fprintf(stderr, "coagflow: %s\n", warning.c_str());
  }

  if (!opt_.resume) {
    stats_.next_output_t = 0;
    stats_.next_snapshot_t = 0;
  }
  const bool tty = opt_.progress && scene_.output.progress && isatty(fileno(stderr));
  const auto wall0 = std::chrono::steady_clock::now();
  auto last_ckpt = wall0, last_row_wall = wall0, last_progress = wall0;
  long long last_row_step = stepper_->steps();
  int status = 0;
  std::string status_text = "finished";
  try {
    for (;;) {
      const long long s = stepper_->steps();
      const double t = time();
      if (t >= stats_.next_output_t - 0.5 * dt) {
        const auto now = std::chrono::steady_clock::now();
        const double wall = std::chrono::duration<double>(now - last_row_wall).count();
        output_row(wall > 0 && s > last_row_step ? (s - last_row_step) / wall : kNaN);
        last_row_wall = now;
        last_row_step = s;
        stats_.next_output_t += out_dt;
      }
      if (t >= stats_.next_snapshot_t - 0.5 * dt) {
        write_snapshot();
        stats_.next_snapshot_t += snap_dt;
      }
      if (end_step >= 0 && s >= end_step) break;
      const auto now = std::chrono::steady_clock::now();
      if (std::chrono::duration<double>(now - last_ckpt).count() > scene_.output.checkpoint_interval_s) {
        write_checkpoint();
        last_ckpt = now;
      }
      if (tty && std::chrono::duration<double>(now - last_progress).count() > 0.5) {
        const double el = std::chrono::duration<double>(now - wall0).count();
        const double sps = el > 0 ? (s - stats_.start_step) / el : 0;
        const double eta = sps > 0 && end_step >= 0 ? (end_step - s) / sps : 0;
        std::fprintf(stderr, "\r t = %.3e s  tGphi = %.4f  %.3g steps/s  ETA %.0f s  clusters %s  wall-attached %s   ",
                     t, tGphi(), sps, eta, rows_.empty() ? "-" : std::to_string((long long)rows_.back()[3]).c_str(),
                     rows_.empty() ? "-" : std::to_string((long long)rows_.back()[5]).c_str());
        last_progress = now;
      }
      auto sort_due = [&](long long step) { return scene_.time.sort_every > 0 && step % scene_.time.sort_every == 0; };
      if (!fluid_) {
        // Without a fluid the flow is fixed: run up to the next step at which
        // the loop has something to do (an output row, a snapshot, the end,
        // a spatial sort) as one batch, which the explicit integrator fuses
        // (TimeStepper::advance). At most ~4e6 particle-steps a batch, so the
        // checkpoint and progress clocks above are still read often.
        const long long s0 = stepper_->steps();
        const long long cap = std::max<long long>(1, std::min<long long>(256, 4000000LL / std::max(1, P_.n)));
        long long k = 1;
        auto quiet = [&](long long step) {  // nothing for the loop to do before this step
          const double ts = static_cast<double>(step) * dt;
          return ts < stats_.next_output_t - 0.5 * dt && ts < stats_.next_snapshot_t - 0.5 * dt &&
                 (end_step < 0 || step < end_step) &&
                 !sort_due(step);
        };
        while (k < cap && quiet(s0 + k)) ++k;
        if (sort_due(s0)) sort_particles();
        stepper_->advance(static_cast<int>(k), flow_, [&](const StepStats& st) {
          last_ = st;
          stats_.eta_force_sum += st.upper_wall_force_x;
          ++stats_.eta_samples;
        });
        kill_if_asked();
        continue;
      }
      // One fluid step's worth of particle steps with the fluid frozen.
      for (int k = 0; k < substeps; ++k) {
        if (sort_due(stepper_->steps())) sort_particles();
        if (fluid_) update_flow_at_particles();
        last_ = stepper_->step(flow_);
        kill_if_asked();
        if (fluid_) {
          // Reaction on the fluid: the drag at the end-of-step velocity, averaged over the sub-steps.
          auto sum = drag_sum_;
          auto du = drag_now_;
          drag_on_particles(P_, ip_.viscosity, flow_, du);
          Kokkos::parallel_for(
              "coagflow::drag_accumulate", Kokkos::RangePolicy<ExecSpace>(0, P_.n), KOKKOS_LAMBDA(int i) {
                for (int c = 0; c < 3; ++c) sum(i, c) += du(i, c);
              });
        } else {
          stats_.eta_force_sum += last_.upper_wall_force_x;
          ++stats_.eta_samples;
        }
        if (end_step >= 0 && stepper_->steps() >= end_step) break;
      }
      if (fluid_) {
        fluid_->clear_particle_force();
        fluid_->add_particle_reaction(P_, drag_sum_, Real(1.0 / substeps));
        Kokkos::deep_copy(drag_sum_, 0);
        fluid_->deposit_volume_fraction(P_);
        fluid_->step(dt_fluid);
        stats_.eta_force_sum += fluid_->top_wall_force_x() + last_.upper_wall_force_x;
        ++stats_.eta_samples;
      }
    }
  } catch (const InstabilityError& e) {
    status = 3;
    status_text = std::string("stopped by the stability guard: ") + e.what();
    log(status_text);
    if (tty) std::fprintf(stderr, "\n");
    // Only a checkpoint this run wrote is there (a new run removes old ones).
    const std::string kept = fs::exists(dir + "/checkpoint.h5")
                                 ? "the last good checkpoint is kept in " + dir + "/checkpoint.h5"
                                 : "no checkpoint was written before it (one is written every "
                                   "output.checkpoint_interval_s of wall-clock time)";
    std::fprintf(stderr, "coagflow: %s\ncoagflow: %s\n", e.what(), kept.c_str());
  }
  if (tty) std::fprintf(stderr, "\n");
  const double wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  if (status == 0) {
    if (rows_.empty() || rows_.back()[0] != stepper_->steps()) output_row(kNaN);
    if (snapshots_->frames() == 0 || stats_.next_snapshot_t - snap_dt < time() - 0.5 * dt) write_snapshot();
    write_checkpoint();
  }
  series_->flush();
  write_summary(wall_time, status_text);
  log(status_text + " after " + std::to_string(stepper_->steps()) + " steps, " + std::to_string(wall_time) + " s");
  return status;
}

void Simulation::output_row(double steps_per_s) {
  const ClusterSummary cs = analyse_clusters(P_, C_, Box{Real(L_)}, labels_, wall_attached_);
  const int N = P_.n;
  const double t = time();
  auto record = [&](double& slot, int value, double crit) {
    if (slot < 0 && value >= crit) slot = t;
  };
  record(stats_.t_c_third, cs.n_p, N / 3.0);
  record(stats_.t_c_hundredth, cs.n_p, N / 100.0);
  record(stats_.t_f_third, cs.n_w, N / 3.0);
  record(stats_.t_f_hundredth, cs.n_w, N / 100.0);
  // Kinetic energy and largest speed.
  auto v = P_.v;
  auto om = P_.omega;
  auto m = P_.mass;
  auto I = P_.inertia;
  double ke = 0, vmax2 = 0;
  Kokkos::parallel_reduce(
      "coagflow::kinetic_energy", Kokkos::RangePolicy<ExecSpace>(0, N),
      KOKKOS_LAMBDA(int i, double& e, double& s2) {
        const double v2 = v(i, 0) * v(i, 0) + v(i, 1) * v(i, 1) + v(i, 2) * v(i, 2);
        const double w2 = om(i, 0) * om(i, 0) + om(i, 1) * om(i, 1) + om(i, 2) * om(i, 2);
        e += 0.5 * m(i) * v2 + 0.5 * I(i) * w2;
        if (v2 > s2) s2 = v2;
      },
      ke, Kokkos::Max<double>(vmax2));
  const double G = scene_.flow.shear_rate, eta_f = scene_.flow.viscosity;
  double eta_r = kNaN, eta_window = kNaN;
  if (fluid_ && G > 0) {
    eta_r = (fluid_->top_wall_force_x() + last_.upper_wall_force_x) / (L_ * L_ * G * eta_f);
    if (stats_.eta_samples > 0) eta_window = stats_.eta_force_sum / stats_.eta_samples / (L_ * L_ * G * eta_f);
  }
  stats_.eta_force_sum = 0;
  stats_.eta_samples = 0;
  std::vector<double> row = {static_cast<double>(stepper_->steps()),
                             t,
                             tGphi(),
                             double(cs.n_clusters),
                             double(cs.n_p),
                             double(cs.n_w),
                             cs.Rg_z,
                             cs.Rg_n,
                             double(cs.largest),
                             eta_r,
                             ke,
                             last_.max_overlap_ratio * scene_.particles.radius,
                             steps_per_s,
                             eta_window,
                             std::sqrt(vmax2),
                             double(stepper_->neighbors().builds),
                             double(cs.n_percolating),
                             cs.fractal_dimension,
                             cs.mean_asphericity,
                             double(last_.wall_contacts),
                             double(last_.cg_iterations)};
  series_->row(row);
  rows_.push_back(row);
}

void Simulation::write_snapshot() {
  analyse_clusters(P_, C_, Box{Real(L_)}, labels_, wall_attached_);
  io::SnapshotFrame f;
  f.time = time();
  f.tGphi = tGphi();
  f.step = stepper_->steps();
  f.n = P_.n;
  auto id = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), P_.id);
  f.position = in_id_order(host_vector(P_.x), id, 3);
  f.velocity = in_id_order(host_vector(P_.v), id, 3);
  f.angular_velocity = in_id_order(host_vector(P_.omega), id, 3);
  f.radius = in_id_order(host_vector(P_.radius), id, 1);
  auto lab = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), labels_);
  auto wa = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), wall_attached_);
  // The labels name each cluster by its smallest storage index; the file
  // names it by its smallest particle id (the same thing in id order), so a
  // cluster keeps its number across sorts.
  std::vector<int> smallest_id(P_.n, std::numeric_limits<int>::max());
  for (int i = 0; i < P_.n; ++i) smallest_id[lab(i)] = std::min(smallest_id[lab(i)], id(i));
  std::vector<int> cluster(P_.n);
  for (int i = 0; i < P_.n; ++i) cluster[i] = smallest_id[lab(i)];
  f.cluster_id = in_id_order(cluster, id, 1);
  f.wall_attached = in_id_order(std::vector<int>(wa.data(), wa.data() + P_.n), id, 1);
  if (fluid_) {
    f.cells = fluid_->cells();
    fluid_->cell_centre_fields(f.fluid_velocity, f.fluid_pressure, f.fluid_volume_fraction);
  }
  snapshots_->append(f);
}

void Simulation::write_checkpoint() {
  io::CheckpointData d;
  d.step = stepper_->steps();
  d.time = time();
  d.scene_toml = scene_to_toml(scene_);
  const size_t n = static_cast<size_t>(P_.n);
  d.real_arrays["particles/x"] = host_vector(P_.x);
  d.real_arrays["particles/v"] = host_vector(P_.v);
  d.real_arrays["particles/omega"] = host_vector(P_.omega);
  d.real_arrays["particles/radius"] = host_vector(P_.radius);
  d.shapes["particles/x"] = d.shapes["particles/v"] = d.shapes["particles/omega"] = {n, 3};
  // Stored in the current (sorted) order with the ids, so a resumed run
  // continues in exactly the memory order, hence summation order, it had.
  auto id = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), P_.id);
  d.int_arrays["particles/id"].assign(id.data(), id.data() + id.size());
  mirror_contact_histories(C_);  // both slots of a pair hold its history in the file
  auto partner = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), C_.partner);
  d.int_arrays["contacts/partner"].assign(partner.data(), partner.data() + partner.size());
  d.shapes["contacts/partner"] = {n, size_t(kMaxContacts)};
  d.real_arrays["contacts/slide"] = host_vector(C_.slide);
  d.real_arrays["contacts/roll"] = host_vector(C_.roll);
  d.real_arrays["contacts/twist"] = host_vector(C_.twist);
  d.shapes["contacts/slide"] = d.shapes["contacts/roll"] = {n, size_t(kMaxContacts), 3};
  d.shapes["contacts/twist"] = {n, size_t(kMaxContacts)};
  auto wc = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), C_.wall_contact);
  d.int_arrays["contacts/wall_contact"].assign(wc.data(), wc.data() + wc.size());
  d.real_arrays["contacts/wall_slide"] = host_vector(C_.wall_slide);
  d.real_arrays["contacts/wall_roll"] = host_vector(C_.wall_roll);
  d.real_arrays["contacts/wall_twist"] = host_vector(C_.wall_twist);
  d.shapes["contacts/wall_slide"] = d.shapes["contacts/wall_roll"] = {n, 3};
  if (fluid_) {
    const fluid::FluidState st = fluid_->state();
    d.real_arrays["fluid/u"] = st.u;
    d.real_arrays["fluid/v"] = st.v;
    d.real_arrays["fluid/w"] = st.w;
    d.real_arrays["fluid/p"] = st.p;
    d.real_arrays["fluid/phi"] = st.phi;
    d.real_arrays["fluid/phi_prev"] = st.phi_prev;
    d.scalars["fluid/volume_fraction_set"] = st.volume_fraction_set ? 1 : 0;
  }
  d.scalars["stats/t_c_third"] = stats_.t_c_third;
  d.scalars["stats/t_c_hundredth"] = stats_.t_c_hundredth;
  d.scalars["stats/t_f_third"] = stats_.t_f_third;
  d.scalars["stats/t_f_hundredth"] = stats_.t_f_hundredth;
  d.scalars["stats/next_output_t"] = stats_.next_output_t;
  d.scalars["stats/next_snapshot_t"] = stats_.next_snapshot_t;
  d.scalars["stats/eta_force_sum"] = stats_.eta_force_sum;
  d.scalars["stats/eta_samples"] = double(stats_.eta_samples);
  d.scalars["stats/neighbor_builds"] = double(stepper_->neighbors().builds);
  // The list's schedule: a resumed run rebuilds where this one would.
  d.real_arrays["neighbors/x_at_build"] = host_vector(stepper_->neighbors().build_positions());
  d.shapes["neighbors/x_at_build"] = {n, 3};
  d.scalars["stats/neighbor_build_step"] = double(stepper_->list_build_step());
  d.scalars["stats/neighbor_list_outdated"] = stepper_->list_outdated() ? 1 : 0;
  io::write_checkpoint(opt_.run_dir + "/checkpoint.h5", d);
}

void Simulation::restore_checkpoint() {
  const io::CheckpointData d = io::read_checkpoint(opt_.run_dir + "/checkpoint.h5");
  const auto& ra = d.real_arrays;
  auto get = [&](const std::string& k) -> const std::vector<double>& {
    auto it = ra.find(k);
    if (it == ra.end()) throw std::runtime_error(opt_.run_dir + "/checkpoint.h5: missing array '" + k + "'");
    return it->second;
  };
  // Time is counted in steps of time.dt: another step would move every
  // time the run has written (and its output cadence).
  const double dt_written = d.step > 0 ? d.time / double(d.step) : scene_.time.dt;
  if (std::fabs(dt_written - scene_.time.dt) > 1e-12 * scene_.time.dt)
    throw std::invalid_argument(opt_.run_dir + "/checkpoint.h5: written with time.dt = " + seconds_text(dt_written) +
                                ", the scene has time.dt = " + seconds_text(scene_.time.dt) +
                                ": a run resumes with the step it was run with (start a new run for another)");
  if (get("particles/x").size() != 3 * static_cast<size_t>(P_.n))
    throw std::runtime_error(opt_.run_dir + "/checkpoint.h5: particle count differs from the scene");
  set_from_vector(P_.x, get("particles/x"));
  set_from_vector(P_.v, get("particles/v"));
  set_from_vector(P_.omega, get("particles/omega"));
  set_from_vector(P_.radius, get("particles/radius"));
  {
    // Checkpoints without ids (written before spatial sorting) are in id order.
    auto id = Kokkos::create_mirror_view(P_.id);
    const auto it = d.int_arrays.find("particles/id");
    if (it != d.int_arrays.end() && it->second.size() != id.size())
      throw std::runtime_error(opt_.run_dir + "/checkpoint.h5: particles/id has the wrong size");
    for (size_t i = 0; i < id.size(); ++i) id(i) = it != d.int_arrays.end() ? static_cast<int>(it->second[i]) : int(i);
    Kokkos::deep_copy(P_.id, id);
    discard_contact_records(C_);  // the tables are rewritten; rebuild_neighbors() below loads new records
    auto h = Kokkos::create_mirror_view(C_.partner);
    const auto& src = d.int_arrays.at("contacts/partner");
    for (size_t i = 0; i < h.size(); ++i) h.data()[i] = static_cast<int>(src[i]);
    Kokkos::deep_copy(C_.partner, h);
    auto w = Kokkos::create_mirror_view(C_.wall_contact);
    const auto& ws = d.int_arrays.at("contacts/wall_contact");
    for (size_t i = 0; i < w.size(); ++i) w.data()[i] = static_cast<int>(ws[i]);
    Kokkos::deep_copy(C_.wall_contact, w);
  }
  set_from_vector(C_.slide, get("contacts/slide"));
  set_from_vector(C_.roll, get("contacts/roll"));
  set_from_vector(C_.twist, get("contacts/twist"));
  set_from_vector(C_.wall_slide, get("contacts/wall_slide"));
  set_from_vector(C_.wall_roll, get("contacts/wall_roll"));
  set_from_vector(C_.wall_twist, get("contacts/wall_twist"));
  // Masses follow from the radii, as a new run computes them.
  {
    auto R = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), P_.radius);
    auto m = Kokkos::create_mirror_view(P_.mass);
    auto I = Kokkos::create_mirror_view(P_.inertia);
    for (int i = 0; i < P_.n; ++i) {
      m(i) = sphere_mass(R(i), scene_.particles.density);
      I(i) = sphere_inertia(R(i), m(i));
    }
    Kokkos::deep_copy(P_.mass, m);
    Kokkos::deep_copy(P_.inertia, I);
  }
  if (fluid_) {
    fluid::FluidState st;
    st.u = get("fluid/u");
    st.v = get("fluid/v");
    st.w = get("fluid/w");
    st.p = get("fluid/p");
    st.phi = get("fluid/phi");
    st.phi_prev = get("fluid/phi_prev");
    st.volume_fraction_set = d.scalars.at("fluid/volume_fraction_set") != 0;
    fluid_->set_state(st);
    update_flow_at_particles();
  }
  stats_.t_c_third = d.scalars.at("stats/t_c_third");
  stats_.t_c_hundredth = d.scalars.at("stats/t_c_hundredth");
  stats_.t_f_third = d.scalars.at("stats/t_f_third");
  stats_.t_f_hundredth = d.scalars.at("stats/t_f_hundredth");
  stats_.next_output_t = d.scalars.at("stats/next_output_t");
  stats_.next_snapshot_t = d.scalars.at("stats/next_snapshot_t");
  stats_.eta_force_sum = d.scalars.at("stats/eta_force_sum");
  stats_.eta_samples = static_cast<long long>(d.scalars.at("stats/eta_samples"));
  stepper_->set_steps(d.step);
  if (ra.count("neighbors/x_at_build")) {
    PosView x_at_build("coagflow::restored_x_at_build", P_.n);
    set_from_vector(x_at_build, get("neighbors/x_at_build"));
    stepper_->restore_list(x_at_build, static_cast<long long>(d.scalars.at("stats/neighbor_build_step")),
                           d.scalars.at("stats/neighbor_list_outdated") != 0);
  } else {
    stepper_->rebuild_neighbors();  // a checkpoint without the list's schedule
  }
  stepper_->neighbors().builds = static_cast<long long>(d.scalars.at("stats/neighbor_builds"));
  stats_.start_step = d.step;
  // Rows and frames written after the checkpoint will be written again.
  io::TimeseriesWriter::truncate_after_step(opt_.run_dir + "/timeseries.csv", d.step);
  std::ifstream in(opt_.run_dir + "/timeseries.csv");
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) row.push_back(cell.empty() ? kNaN : std::stod(cell));
    if (!row.empty()) rows_.push_back(row);
  }
  std::ifstream log_in(opt_.run_dir + "/log.txt");
  std::stringstream old_log;
  old_log << log_in.rdbuf();
  log_text_ = old_log.str();
}

void Simulation::write_summary(double wall_time_s, const std::string& status) {
  using nlohmann::json;
  const double G = scene_.flow.shear_rate, phi = scene_.scene.volume_fraction;
  auto time_or_null = [](double t) { return t < 0 ? json(nullptr) : json(t); };
  auto tgp_or_null = [&](double t) { return t < 0 ? json(nullptr) : json(t * G * phi); };
  json j;
  j["t_c"] = {{"N/3", time_or_null(stats_.t_c_third)}, {"N/100", time_or_null(stats_.t_c_hundredth)}};
  j["t_f"] = {{"N/3", time_or_null(stats_.t_f_third)}, {"N/100", time_or_null(stats_.t_f_hundredth)}};
  j["tGphi_c"] = {{"N/3", tgp_or_null(stats_.t_c_third)}, {"N/100", tgp_or_null(stats_.t_c_hundredth)}};
  j["tGphi_f"] = {{"N/3", tgp_or_null(stats_.t_f_third)}, {"N/100", tgp_or_null(stats_.t_f_hundredth)}};
  // Steady state: mean and standard deviation over the last steady_window of the run's rows.
  json steady;
  double t_end = rows_.empty() ? 0 : rows_.back()[1];
  const double t_from = t_end * (1.0 - scene_.output.steady_window);
  auto column = [&](const std::string& name) {
    const size_t c = std::find(kColumns.begin(), kColumns.end(), name) - kColumns.begin();
    double s = 0, s2 = 0;
    long long k = 0;
    for (const auto& r : rows_)
      if (r.size() > c && r[1] >= t_from && std::isfinite(r[c])) {
        s += r[c];
        s2 += r[c] * r[c];
        ++k;
      }
    if (k == 0) return json{{"mean", nullptr}, {"std", nullptr}, {"samples", 0}};
    const double mean = s / k, var = std::max(0.0, s2 / k - mean * mean);
    return json{{"mean", mean}, {"std", std::sqrt(var)}, {"samples", k}};
  };
  for (const char* name : {"Rg_z", "Rg_n", "eta_r", "eta_r_window", "n_p", "n_w", "n_clusters", "largest_cluster",
                           "fractal_dimension", "asphericity"})
    steady[name] = column(name);
  steady["window_tGphi"] = {t_from * G * phi, t_end * G * phi};
  j["steady"] = steady;
  j["steps"] = stepper_->steps();
  j["wall_time_s"] = wall_time_s;
  j["steps_per_s"] = wall_time_s > 0 ? (stepper_->steps() - stats_.start_step) / wall_time_s : 0.0;
  j["neighbor_rebuilds"] = stepper_->neighbors().builds;
  j["backend"] = backend_name();
  j["precision"] = kPrecisionName;
  j["version"] = std::string(version_string()) + " (" + git_revision() + ")";
  j["status"] = status;
  j["n_particles"] = P_.n;
  j["box_m"] = L_;
  j["scene"] = json::parse(scene_to_json(scene_));
  io::write_text_atomic(opt_.run_dir + "/summary.json", j.dump(2) + "\n");
}

}  // namespace coagflow
