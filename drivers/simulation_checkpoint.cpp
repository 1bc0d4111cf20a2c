// The checkpoint a run writes and resumes from: every state a resumed run
// needs to go on with the same bits (docs/determinism.md), in storage order.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>

#include "core/scene/scene_io.hpp"
#include "drivers/checkpoint.hpp"
#include "drivers/host_arrays.hpp"
#include "drivers/simulation.hpp"
#include "drivers/timeseries_writer.hpp"
#include "fluid/navier_stokes.hpp"

namespace coagflow {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
std::string seconds_text(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g s", s);
  return buf;
}
}  // namespace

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
    const fluid::FluidState st = fluid_->solver().state();
    d.real_arrays["fluid/u"] = st.u;
    d.real_arrays["fluid/v"] = st.v;
    d.real_arrays["fluid/w"] = st.w;
    d.real_arrays["fluid/p"] = st.p;
    d.real_arrays["fluid/phi"] = st.phi;
    d.real_arrays["fluid/phi_prev"] = st.phi_prev;
    d.scalars["fluid/volume_fraction_set"] = st.volume_fraction_set ? 1 : 0;
  }
  d.scalars["stats/t_c_third"] = stats_.times.t_c_third;
  d.scalars["stats/t_c_hundredth"] = stats_.times.t_c_hundredth;
  d.scalars["stats/t_f_third"] = stats_.times.t_f_third;
  d.scalars["stats/t_f_hundredth"] = stats_.times.t_f_hundredth;
  d.scalars["stats/next_output_t"] = stats_.next_output_t;
  d.scalars["stats/next_snapshot_t"] = stats_.next_snapshot_t;
  d.scalars["stats/eta_force_sum"] = stats_.eta_force_sum;
  d.scalars["stats/eta_samples"] = double(stats_.eta_samples);
  d.scalars["stats/momentum/start"] = stats_.momentum.start;
  d.scalars["stats/momentum/impulse"] = stats_.momentum.impulse;
  d.scalars["stats/momentum/top_impulse"] = stats_.momentum.top_impulse;
  const BulkStressWindow& sw = stats_.stress;
  d.scalars["stats/stress/top_force_sum"] = sw.top_force_sum;
  d.scalars["stats/stress/drag_moment_sum"] = sw.drag_moment_sum;
  d.scalars["stats/stress/particle_samples"] = double(sw.particle_samples);
  d.scalars["stats/stress/fluid_stress_sum"] = sw.fluid_stress_sum;
  d.scalars["stats/stress/stresslet_moment_sum"] = sw.stresslet_moment_sum;
  d.scalars["stats/stress/fluid_samples"] = double(sw.fluid_samples);
  for (int a = 0; a < 3; ++a) d.scalars["stats/stress/normal_sum_" + std::to_string(a)] = sw.normal_sum[a];
  d.scalars["stats/stress/start_moment"] = sw.start_moment;
  d.scalars["stats/stress/start_time"] = sw.start_time;
  d.scalars["stats/neighbor_builds"] = double(stepper_->neighbors().builds);
  // The list's schedule: a resumed run rebuilds where this one would.
  d.real_arrays["neighbors/x_at_build"] = host_vector(stepper_->neighbors().build_positions());
  d.shapes["neighbors/x_at_build"] = {n, 3};
  d.scalars["stats/neighbor_build_step"] = double(stepper_->list_build_step());
  d.scalars["stats/neighbor_list_outdated"] = stepper_->list_outdated() ? 1 : 0;
  if (events_) {
    events_->flush();
    events_->save(d);
  }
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
    fluid_->solver().set_state(st);
    fluid_->interpolate(P_, flow_);
    fluid_->refresh_pressure_force(P_);  // checkpoints fall between fluid steps
  }
  stats_.times.t_c_third = d.scalars.at("stats/t_c_third");
  stats_.times.t_c_hundredth = d.scalars.at("stats/t_c_hundredth");
  stats_.times.t_f_third = d.scalars.at("stats/t_f_third");
  stats_.times.t_f_hundredth = d.scalars.at("stats/t_f_hundredth");
  // A checkpoint without the events' tables (events off when it was written):
  // the first check after the resume takes the clusters afresh.
  if (events_ && d.scalars.count("events/have_before")) events_->restore(d);
  stats_.next_output_t = d.scalars.at("stats/next_output_t");
  stats_.next_snapshot_t = d.scalars.at("stats/next_snapshot_t");
  stats_.eta_force_sum = d.scalars.at("stats/eta_force_sum");
  stats_.eta_samples = static_cast<long long>(d.scalars.at("stats/eta_samples"));
  // Checkpoints written before the bulk stress and the momentum balance
  // existed start them afresh.
  if (d.scalars.count("stats/momentum/start")) {
    stats_.momentum.start = d.scalars.at("stats/momentum/start");
    stats_.momentum.impulse = d.scalars.at("stats/momentum/impulse");
    stats_.momentum.top_impulse = d.scalars.at("stats/momentum/top_impulse");
  }
  if (d.scalars.count("stats/stress/start_time")) {
    BulkStressWindow& sw = stats_.stress;
    sw.top_force_sum = d.scalars.at("stats/stress/top_force_sum");
    sw.drag_moment_sum = d.scalars.at("stats/stress/drag_moment_sum");
    sw.particle_samples = static_cast<long long>(d.scalars.at("stats/stress/particle_samples"));
    sw.fluid_stress_sum = d.scalars.at("stats/stress/fluid_stress_sum");
    sw.stresslet_moment_sum = d.scalars.at("stats/stress/stresslet_moment_sum");
    sw.fluid_samples = static_cast<long long>(d.scalars.at("stats/stress/fluid_samples"));
    for (int a = 0; a < 3; ++a) sw.normal_sum[a] = d.scalars.at("stats/stress/normal_sum_" + std::to_string(a));
    sw.start_moment = d.scalars.at("stats/stress/start_moment");
    sw.start_time = d.scalars.at("stats/stress/start_time");
  }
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

}  // namespace coagflow
