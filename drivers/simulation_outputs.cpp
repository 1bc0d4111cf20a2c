// What a run writes while it runs: a time-series row (the diagnostics), a
// snapshot frame, the log, and at the end the summary.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>

#include "core/scene/scene_io.hpp"
#include "drivers/atomic_file.hpp"
#include "drivers/cluster_stats.hpp"
#include "drivers/host_arrays.hpp"
#include "drivers/scene_json.hpp"
#include "drivers/simulation.hpp"
#include "drivers/snapshot_writer.hpp"
#include "drivers/timeseries_writer.hpp"
#include "drivers/version.hpp"
#include "fluid/navier_stokes.hpp"
#include "kernels/cluster_counts.hpp"

namespace coagflow {

const std::vector<std::string>& timeseries_columns() {
  static const std::vector<std::string> columns = {
      "step", "t", "tGphi", "n_clusters", "n_p", "n_w", "Rg_z", "Rg_n", "largest_cluster", "eta_r",
      "kinetic_energy", "max_overlap", "steps_per_s", "eta_r_window", "max_speed", "neighbor_rebuilds",
      "n_percolating", "fractal_dimension", "asphericity", "wall_contacts", "cg_iterations",
      "sigma_xy_fluid", "sigma_xy_particles", "sigma_xy_stresslet", "sigma_xy_interparticle", "N1", "N2",
      "eta_r_bulk", "momentum_residual"};
  return columns;
}

namespace fs = std::filesystem;

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
}  // namespace

void Simulation::output_row(double steps_per_s) {
  const ClusterSummary cs = analyse_clusters(P_, C_, Box{Real(L_)}, labels_, wall_attached_);
  const int N = P_.n;
  const double t = time();
  stats_.times.record_n_p(t, N, cs.n_p);
  stats_.times.record_n_w(t, N, cs.n_w);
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
    eta_r = (fluid_->solver().top_wall_force_x() + last_.upper_wall_force_x) / (L_ * L_ * G * eta_f);
    if (stats_.eta_samples > 0) eta_window = stats_.eta_force_sum / stats_.eta_samples / (L_ * L_ * G * eta_f);
  }
  stats_.eta_force_sum = 0;
  stats_.eta_samples = 0;
  // Two-way runs: the bulk stress over the same window (sum_i m_i y_i v_x,i
  // closes it) and the momentum balance so far (the particles' sum_i m_i v_x,i).
  BulkStress bulk;
  double eta_bulk = kNaN, momentum_residual = kNaN;
  if (fluid_) {
    auto x = P_.x;
    double moment = 0, particle_momentum = 0;
    Kokkos::parallel_reduce(
        "coagflow::particle_momenta", Kokkos::RangePolicy<ExecSpace>(0, N),
        KOKKOS_LAMBDA(int i, double& y_moment, double& momentum) {
          const double p = double(m(i)) * double(v(i, 0));
          y_moment += double(x(i, 1)) * p;
          momentum += p;
        },
        moment, particle_momentum);
    bulk = close_window(stats_.stress, t, moment, L_);
    if (G > 0) eta_bulk = bulk.total() / (G * eta_f);
    momentum_residual = stats_.momentum.residual(particle_momentum + double(fluid_->solver().fluid_momentum().x));
  }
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
                             double(last_.cg_iterations),
                             bulk.fluid,
                             bulk.stresslet + bulk.interparticle,
                             bulk.stresslet,
                             bulk.interparticle,
                             bulk.N1,
                             bulk.N2,
                             eta_bulk,
                             momentum_residual};
  series_->row(row);
  rows_.push_back(row);
}

void Simulation::after_step_diagnostics() {
  const long long step = stepper_->steps();
  const int every_events = scene_.output.events_check_steps;
  if (events_ && step % every_events == 0) events_->check(P_, C_, step, time(), tGphi());
  const int every = scene_.output.crossing_check_steps;
  if (every <= 0 || step % every != 0) return;
  // Only the adhesive lower wall holds particles (n_w = 0 otherwise).
  const bool n_w_open = scene_.walls.lower == "adhesive" && stats_.times.n_w_pending();
  if (stats_.times.n_p_pending()) stats_.times.record_n_p(time(), P_.n, count_particles_in_clusters(C_, P_.n));
  if (n_w_open) stats_.times.record_n_w(time(), P_.n, count_wall_attached(C_, P_.n, labels_, cluster_scratch_));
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
    f.cells = fluid_->solver().cells();
    fluid_->solver().cell_centre_fields(f.fluid_velocity, f.fluid_pressure, f.fluid_volume_fraction);
  }
  snapshots_->append(f);
}

void Simulation::log(const std::string& line) {
  log_text_ += line + "\n";
  if (!opt_.run_dir.empty() && fs::exists(opt_.run_dir)) io::write_text_atomic(opt_.run_dir + "/log.txt", log_text_);
}

void Simulation::write_summary(double wall_time_s, const std::string& status) {
  using nlohmann::json;
  const TimeUnit unit = time_unit(scene_);
  auto time_or_null = [](double t) { return t < 0 ? json(nullptr) : json(t); };
  auto tgp_or_null = [&](double t) { return t < 0 ? json(nullptr) : json(t * unit.rate); };
  json j;
  j["time_unit"] = {{"name", unit.name}, {"seconds", unit.seconds()}};
  j["t_c"] = {{"N/3", time_or_null(stats_.times.t_c_third)}, {"N/100", time_or_null(stats_.times.t_c_hundredth)}};
  j["t_f"] = {{"N/3", time_or_null(stats_.times.t_f_third)}, {"N/100", time_or_null(stats_.times.t_f_hundredth)}};
  j["tGphi_c"] = {{"N/3", tgp_or_null(stats_.times.t_c_third)}, {"N/100", tgp_or_null(stats_.times.t_c_hundredth)}};
  j["tGphi_f"] = {{"N/3", tgp_or_null(stats_.times.t_f_third)}, {"N/100", tgp_or_null(stats_.times.t_f_hundredth)}};
  // The same times as particle steps (t = step dt), resolved to crossing_check_steps.
  auto step_or_null = [&](double t) { return t < 0 ? json(nullptr) : json(std::llround(t / scene_.time.dt)); };
  j["crossing_step"] = {
      {"n_p", {{"N/3", step_or_null(stats_.times.t_c_third)}, {"N/100", step_or_null(stats_.times.t_c_hundredth)}}},
      {"n_w", {{"N/3", step_or_null(stats_.times.t_f_third)}, {"N/100", step_or_null(stats_.times.t_f_hundredth)}}}};
  j["crossing_check_steps"] = scene_.output.crossing_check_steps;
  j["events"] = events_ ? json(events_->events_written()) : json(nullptr);
  // Steady state: mean and standard deviation over the last steady_window of the run's rows.
  json steady;
  double t_end = rows_.empty() ? 0 : rows_.back()[1];
  const double t_from = t_end * (1.0 - scene_.output.steady_window);
  auto column = [&](const std::string& name) {
    const size_t c = std::find(timeseries_columns().begin(), timeseries_columns().end(), name) - timeseries_columns().begin();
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
  for (const char* name : {"Rg_z", "Rg_n", "eta_r", "eta_r_window", "eta_r_bulk", "sigma_xy_fluid",
                           "sigma_xy_particles", "sigma_xy_stresslet", "sigma_xy_interparticle", "N1", "N2",
                           "n_p", "n_w", "n_clusters", "largest_cluster", "fractal_dimension", "asphericity"})
    steady[name] = column(name);
  steady["window_tGphi"] = {t_from * unit.rate, t_end * unit.rate};
  j["steady"] = steady;
  j["steps"] = stepper_->steps();
  j["wall_time_s"] = wall_time_s;
  j["steps_per_s"] = wall_time_s > 0 ? (stepper_->steps() - stats_.start_step) / wall_time_s : 0.0;
  j["neighbor_rebuilds"] = stepper_->neighbors().builds;
  j["backend"] = ExecSpace::name();
  j["precision"] = kPrecisionName;
  j["version"] = std::string(version_string()) + " (" + git_revision() + ")";
  j["status"] = status;
  j["n_particles"] = P_.n;
  j["box_m"] = L_;
  j["scene"] = json::parse(scene_to_json(scene_));
  io::write_text_atomic(opt_.run_dir + "/summary.json", j.dump(2) + "\n");
}

}  // namespace coagflow
