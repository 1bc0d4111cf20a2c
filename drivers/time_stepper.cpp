#include "drivers/time_stepper.hpp"

#include <limits>
#include <sstream>

#include "kernels/brownian_forces.hpp"
#include "kernels/host/home_shares.hpp"
#include "kernels/particle_stress.hpp"

namespace coagflow {

// The list must hold every pair that can interact before the next rebuild:
// the largest centre distance is 2 R_max + the reach of any pair law
// (DLVO cut-off, lubrication window, JKR break distance deltaC).
Real neighbor_cutoff(const Particles& P, const InteractionParams& ip) {
  Real rmax = 0;
  auto R = P.radius;
  Kokkos::parallel_reduce(
      "coagflow::max_radius", Kokkos::RangePolicy<ExecSpace>(0, P.n),
      KOKKOS_LAMBDA(int i, Real& m) { m = R(i) > m ? R(i) : m; }, Kokkos::Max<Real>(rmax));
  return 2 * rmax + ip.pair_reach_gap;
}

TimeStepper::TimeStepper(Particles& P, ContactStore& C, const InteractionParams& ip, StepperOptions opt,
                         StepperSeams seams)
    : P_(P), C_(C), ip_(ip), opt_(opt), seams_(seams), nl_(P.n, neighbor_cutoff(P, ip), opt.skin, Box{ip.box}), implicit_(P.n) {
  implicit_.vector_lanes = seams.vector_lanes;
  const Real cutoff = nl_.cutoff;
  if (cutoff + opt.skin > Real(0.5) * ip.box)
    throw std::invalid_argument("the box (" + std::to_string(ip.box) + " m) is smaller than twice the neighbour reach (" +
                                std::to_string(cutoff + opt.skin) + " m): use more particles or a larger scene.box");
  nl_.build(P_);
  if (seams_.contact_records) load_contact_records(C_, nl_.offsets, nl_.neighbors);
  ensure_buffers();
  wall_lub_.ensure(P.n, opt.integrator == Integrator::ImplicitStiff);
  refresh_inverse_masses();
}

void TimeStepper::refresh_inverse_masses() {
  if (static_cast<int>(inv_mass_.extent(0)) != P_.n) {
    inv_mass_ = RealView("coagflow::inv_mass", P_.n);
    inv_inertia_ = RealView("coagflow::inv_inertia", P_.n);
  }
  auto m = P_.mass, I = P_.inertia, im = inv_mass_, iI = inv_inertia_;
  Kokkos::parallel_for(
      "coagflow::inverse_masses", Kokkos::RangePolicy<ExecSpace>(0, P_.n), KOKKOS_LAMBDA(int i) {
        im(i) = Real(1) / m(i);
        iI(i) = Real(1) / I(i);
      });
  // The drag's damping rate (c_d/m), largest first: what ForceAssembly's
  // rate bound reduces to without lubrication.
  auto R = P_.radius;
  const Real visc = seams_.drag ? ip_.viscosity : Real(0);
  using Loc = Kokkos::MaxLoc<Real, int>;
  Loc::value_type best;
  Kokkos::parallel_reduce(
      "coagflow::drag_rate", Kokkos::RangePolicy<ExecSpace>(0, P_.n),
      KOKKOS_LAMBDA(int i, Loc::value_type& b) {
        const Real rate = law::stokes_drag_coefficient(visc, R(i)) * im(i);
        if (rate > b.val) { b.val = rate; b.loc = i; }
      },
      Loc(best));
  drag_rate_.rate = P_.n > 0 ? best.val : Real(0);
  drag_rate_.particle = P_.n > 0 ? best.loc : -1;
}

void TimeStepper::ensure_buffers() {
  const int entries = nl_.total_pairs();
  links_.ensure(entries, opt_.integrator == Integrator::ImplicitStiff);
  pair_results_.ensure(entries);
}

void TimeStepper::relist() {
  write_back_contact_records(C_);  // the records index the old list's entries
  nl_.build(P_);
  if (seams_.contact_records) load_contact_records(C_, nl_.offsets, nl_.neighbors);
}

void TimeStepper::rebuild_neighbors() {
  relist();
  build_step_ = step_;
  ensure_buffers();
  refresh_inverse_masses();
  moved_ = false;
  have_forces_ = false;  // a reordering outside invalidates the stored F(t)
}

void TimeStepper::restore_list(const PosView& x_at_build, long long build_step, bool outdated) {
  const PosView now = P_.x;
  P_.x = x_at_build;
  rebuild_neighbors();
  P_.x = now;
  build_step_ = build_step;
  moved_ = outdated;
}

void TimeStepper::set_external_force(VecView f) {
  if (f.extent(0) != 0 && static_cast<int>(f.extent(0)) != P_.n)
    throw std::invalid_argument("external force: " + std::to_string(f.extent(0)) + " rows for " +
                                std::to_string(P_.n) + " particles");
  external_force_ = f;
  have_forces_ = false;  // velocity Verlet's stored F(t) lacks the new force
}

StepSummary TimeStepper::compute_forces(const FlowAtParticles& flow, Real dt_history, bool implicit, bool kick,
                                        StepStats& st, bool drift_next) {
  // implicit-stiff: the links also carry dt times the stiff forces' restoring stiffness.
  const Real stiff_dt = implicit && opt_.integrator == Integrator::ImplicitStiff ? opt_.dt : Real(0);
  const PairForceStats ps =
      evaluate_pairs(make_pair_evaluator(P_, nl_, C_, ip_, dt_history, implicit, links_, pair_results_, stiff_dt));
  ForceAssembly fa;
  fa.x = P_.x; fa.v = P_.v; fa.om = P_.omega; fa.F = P_.force; fa.T = P_.torque;
  fa.ext = external_force_;
  fa.has_ext = external_force_.extent(0) > 0;
  fa.R = P_.radius; fa.inv_mass = inv_mass_; fa.inv_inertia = inv_inertia_;
  fa.explicit_drag = seams_.drag && !implicit;
  fa.viscosity = ip_.viscosity;
  fa.flow = flow;
  fa.pairs = make_pair_gather(nl_, C_, ip_, links_, pair_results_);
  fa.wall = make_wall_evaluator(P_, C_, ip_, dt_history, implicit, wall_lub_, stiff_dt);
  // Without lubrication the bound is the drag's rate, fixed per particle:
  // checked once per refresh_inverse_masses, not in every step's kernel.
  const bool rate_guard = !implicit && seams_.explicit_rate_guard;
  fa.rate_bound = rate_guard && ip_.lubrication;
  fa.kick = kick;
  fa.drift_next = kick && drift_next;
  fa.box = Box{ip_.box};
  // The next step's drift ends at step_ + 2 (compute_forces runs before ++step_).
  fa.moved = nl_.displacement_check(ip_.shear_rate, (step_ + 2 - build_step_) * opt_.dt);
  fa.dt = opt_.dt; fa.L = ip_.box; fa.vmax = opt_.speed_limit; fa.vmax2 = opt_.speed_limit * opt_.speed_limit;
  // Threads take chunks of 256 particles (blocks of ForceAssembly::kBlock),
  // from their home shares first (kernels/host/home_shares.hpp): the particles stay
  // on the core whose cache holds them, and a core slowed by another process
  // does not keep the other waiting. Each
  // particle's results do not depend on the order; the summary's maxima and
  // counts do not either (ties go to the lower index), and its one
  // floating-point sum, the upper wall's force (a diagnostic, never fed
  // back), is reproducible to round-off, not to the bit, on more than one
  // thread.
  StepSummary sum;
  fa.n = P_.n;
  fa.vector_lanes = seams_.vector_lanes;
  parallel_reduce_on_home_shares("coagflow::force_assembly", fa.call_count(), 256 / ForceAssembly::kBlock, fa, sum);
  st.max_overlap_ratio = math::max(ps.max_overlap_ratio, sum.max_penetration);
  st.upper_wall_force_x = sum.upper_force_x;
  st.lower_wall_force_x = sum.lower_force_x;
  st.wall_contacts = sum.wall_contacts;
  st.vector_blocks = sum.vector_blocks;
  if (ps.overflow || sum.overflow)
    throw InstabilityError("a particle has more than " + std::to_string(kMaxContacts) +
                           " contacts: overlaps are far too large; reduce time.dt");
  if (fa.rate_bound && sum.max_rate * opt_.dt > Real(2)) throw_rate_guard(sum.max_rate, sum.rate_particle);
  if (rate_guard && !fa.rate_bound && drag_rate_.rate * opt_.dt > Real(2))
    throw_rate_guard(drag_rate_.rate, drag_rate_.particle);
  return sum;
}

std::array<double, 3> TimeStepper::pair_virial_diagonal() const {
  PairVirial pv;
  pv.offsets = nl_.offsets; pv.nbr = nl_.neighbors;
  pv.x = P_.x; pv.v = P_.v; pv.om = P_.omega; pv.R = P_.radius;
  pv.res = pair_results_;
  pv.links = links_;
  pv.normal_links = solves_implicitly(opt_.integrator);  // zero where nothing links a pair
  pv.sliding_links = opt_.integrator == Integrator::ImplicitStiff;
  pv.box = Box{ip_.box};
  double xx = 0, yy = 0, zz = 0;
  Kokkos::parallel_reduce(
      "coagflow::pair_virial", Kokkos::RangePolicy<ExecSpace>(0, P_.n),
      KOKKOS_LAMBDA(int i, double& a, double& b, double& c) {
        const Vec3 s = pv(i);
        a += double(s.x); b += double(s.y); c += double(s.z);
      },
      xx, yy, zz);
  return {xx, yy, zz};
}

void TimeStepper::throw_rate_guard(Real rate, int particle) const {
  std::ostringstream msg;
  int id = particle;
  if (particle >= 0 && P_.id.extent(0) > 0) Kokkos::deep_copy(id, Kokkos::subview(P_.id, particle));
  msg << "unstable run: the lubrication and drag damping rate at particle " << id << " is " << rate
      << " 1/s, so the explicit step dt = " << opt_.dt << " s has rate*dt = " << rate * opt_.dt
      << " > 2 (the stability limit of an explicit damping update) at step " << step_
      << ". Use time.integrator = \"implicit\" or reduce time.dt below " << 2 / rate << " s.";
  throw InstabilityError(msg.str());
}

StepStats TimeStepper::step(const FlowAtParticles& flow) {
  const bool rebuild = opt_.rebuild_every > 0 ? (step_ % opt_.rebuild_every == 0) : moved_;
  if (rebuild && step_ > 0) {
    relist();
    build_step_ = step_;
    ensure_buffers();
  }
  moved_ = false;
  StepStats st;
  const Real dt = opt_.dt;
  const Box box{ip_.box};
  StepSummary sum;

  if (solves_implicitly(opt_.integrator)) {
    compute_forces(flow, dt, true, false, st);
    FlowAtParticles fl = flow;
    if (!seams_.drag) fl.prescribed = true, fl.shear_rate = 0;
    const Real visc = seams_.drag ? ip_.viscosity : Real(0);
    // Thermal forces matched to the frictions of the solve that follows.
    if (ip_.brownian_kT > 0)
      add_brownian_forces(P_, nl_, ip_, visc, dt, step_, ip_.brownian_kT, ip_.brownian_seed);
    // implicit-stiff: the sliding links couple translation and rotation.
    const ImplicitSolveResult r =
        opt_.integrator == Integrator::ImplicitStiff
            ? implicit_.solve_coupled(P_, nl_, links_, wall_lub_, C_.wall_contact, visc, fl, dt,
                                      opt_.implicit_tolerance, opt_.implicit_iterations)
            : implicit_.solve(P_, nl_, links_, wall_lub_, visc, fl, dt, opt_.implicit_tolerance,
                              opt_.implicit_iterations);
    st.cg_iterations = r.iterations;
    st.cg_relative_residual = r.relative_residual;
    // The solver raises its tolerance to 16 machine epsilons (1.9e-6 in
    // float); a solve stalled at that floor has converged as far as Real
    // allows, so the failure threshold is never below ten times it.
    const Real fail_residual =
        math::max(opt_.implicit_fail_residual, Real(160) * std::numeric_limits<Real>::epsilon());
    if (!r.converged && r.relative_residual > fail_residual) {
      std::ostringstream msg;
      msg << "unstable run: the implicit solve stopped after " << r.iterations << " iterations (time.implicit_iterations)"
          << " at relative residual " << r.relative_residual << " at step " << step_
          << ". Raise time.implicit_iterations or reduce time.dt (now " << dt << " s).";
      throw InstabilityError(msg.str());
    }
    Drift drift;
    drift.x = P_.x; drift.v = P_.v; drift.om = P_.omega;
    drift.box = box; drift.dt = dt; drift.L = ip_.box; drift.vmax = opt_.speed_limit;
    drift.moved = nl_.displacement_check(ip_.shear_rate, (step_ + 1 - build_step_) * dt);
    drift.n = P_.n;
    drift.vector_lanes = seams_.vector_lanes;
    Kokkos::parallel_reduce("coagflow::drift", Kokkos::RangePolicy<ExecSpace>(0, drift.call_count()), drift, sum);
  } else {
    // Velocity Verlet: kick with F(t) and drift (one kernel), rebuild the
    // list if the drift asks for it, forces at t+dt with the half-step
    // velocity and the closing kick (one kernel with the guard).
    close_explicit_step(flow, open_explicit_step(flow), false, st);
    return st;
  }
  st.vector_blocks += sum.vector_blocks;
  // Implicit: the drift's positions decide the next step's rebuild.
  if (solves_implicitly(opt_.integrator))
    moved_ = !nl_.list_valid(math::sqrt(sum.max_nonaffine2), ip_.shear_rate, (step_ + 1 - build_step_) * dt);
  ++step_;
  if (sum.guard != kGuardOk || st.max_overlap_ratio > opt_.max_overlap)
    throw_guard(sum.guard, sum.guard_particle, st.max_overlap_ratio);
  return st;
}

Real TimeStepper::open_explicit_step(const FlowAtParticles& flow) {
  if (!have_forces_) {
    StepStats unused;
    compute_forces(flow, 0, false, false, unused);
  }
  KickDrift kd;
  kd.x = P_.x; kd.v = P_.v; kd.om = P_.omega; kd.F = P_.force; kd.T = P_.torque;
  kd.inv_mass = inv_mass_; kd.inv_inertia = inv_inertia_; kd.box = Box{ip_.box}; kd.dt = opt_.dt;
  kd.moved = nl_.displacement_check(ip_.shear_rate, (step_ + 1 - build_step_) * opt_.dt);
  StepSummary drifted;
  Kokkos::parallel_reduce("coagflow::kick_drift", Kokkos::RangePolicy<ExecSpace>(0, P_.n), kd, drifted);
  return drifted.max_nonaffine2;
}

Real TimeStepper::close_explicit_step(const FlowAtParticles& flow, Real max_nonaffine2, bool open_next,
                                      StepStats& st) {
  const Real dt = opt_.dt;
  // (A fixed rebuild period is served at the start of step().)
  if (opt_.rebuild_every == 0 &&
      !nl_.list_valid(math::sqrt(max_nonaffine2), ip_.shear_rate, (step_ + 1 - build_step_) * dt)) {
    relist();
    build_step_ = step_ + 1;  // built at the positions of t + dt
    ensure_buffers();
  }
  const StepSummary sum = compute_forces(flow, dt, false, true, st, open_next);
  have_forces_ = true;
  ++step_;
  if (sum.guard != kGuardOk || st.max_overlap_ratio > opt_.max_overlap)
    throw_guard(sum.guard, sum.guard_particle, st.max_overlap_ratio, open_next);
  return open_next ? sum.max_nonaffine2 : Real(0);
}

void TimeStepper::throw_guard(int code, int particle, Real overlap, bool opened_next) const {
  // The message (built only now) says what, when, where and what to change.
  const double dt = opt_.dt;
  std::ostringstream advice;
  advice << " at step " << step_ << " (t = " << step_ * dt << " s). Reduce time.dt (now " << dt << " s)"
         << (opt_.integrator == Integrator::Explicit ? " or use time.integrator = \"implicit\"" : "")
         << "; `coagflow check` prints the largest stable step.";
  std::ostringstream msg;
  if (code != kGuardOk) {
    const int i = particle;
    auto hx = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), Kokkos::subview(P_.x, i, Kokkos::ALL()));
    auto hv = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), Kokkos::subview(P_.v, i, Kokkos::ALL()));
    // The stable id (snapshots, CSV input), not the storage index, which
    // spatial sorting changes.
    int id = i;
    if (P_.id.extent(0) > 0) Kokkos::deep_copy(id, Kokkos::subview(P_.id, i));
    msg << "unstable run: particle " << id;
    if (code == kGuardNotFinite) msg << " has a non-finite position or velocity";
    if (code == kGuardThroughWall) msg << " went through a wall";
    if (code == kGuardTooFast)
      msg << " moves faster than the guard's limit of " << opt_.speed_limit << " m/s (kinetic energy blow-up)";
    // A fused explicit step has already given the particle the next step's
    // half kick and drift when the guard's verdict reaches the host.
    msg << " (" << (opened_next ? "after the next step's half kick and drift: " : "") << "y = " << hx(1)
        << " m of L = " << ip_.box << " m, v = (" << hv(0) << ", " << hv(1) << ", " << hv(2) << ") m/s)";
  } else {
    msg << "unstable run: an overlap reached " << overlap << " R (the guard allows time.max_overlap = "
        << opt_.max_overlap << " R)";
  }
  throw InstabilityError(msg.str() + advice.str());
}

}  // namespace coagflow
