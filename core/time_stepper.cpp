#include "core/time_stepper.hpp"

#include <sstream>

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

TimeStepper::TimeStepper(Particles& P, ContactStore& C, const InteractionParams& ip, StepperOptions opt)
    : P_(P), C_(C), ip_(ip), opt_(opt), nl_(P.n, neighbor_cutoff(P, ip), opt.skin, Box{ip.box}), implicit_(P.n) {
  const Real cutoff = nl_.cutoff;
  if (cutoff + opt.skin > Real(0.5) * ip.box)
    throw std::invalid_argument("the box (" + std::to_string(ip.box) + " m) is smaller than twice the neighbour reach (" +
                                std::to_string(cutoff + opt.skin) + " m): use more particles or a larger scene.box");
  nl_.build(P_);
  links_.ensure(nl_.total_pairs());
  wall_lub_.ensure(P.n);
}

void TimeStepper::set_external_force(VecView f) {
  if (f.extent(0) != 0 && static_cast<int>(f.extent(0)) != P_.n)
    throw std::invalid_argument("external force: " + std::to_string(f.extent(0)) + " rows for " +
                                std::to_string(P_.n) + " particles");
  external_force_ = f;
  have_forces_ = false;  // velocity Verlet's stored F(t) lacks the new force
}

void TimeStepper::compute_forces(const FlowAtParticles& flow, Real dt_history, bool implicit, StepStats& st) {
  // One kernel clears force and torque and adds the external force.
  auto F = P_.force;
  auto T = P_.torque;
  auto ext = external_force_;
  const bool has_ext = ext.extent(0) > 0;
  Kokkos::parallel_for(
      "coagflow::reset_forces", Kokkos::RangePolicy<ExecSpace>(0, P_.n), KOKKOS_LAMBDA(int i) {
        for (int d = 0; d < 3; ++d) {
          F(i, d) = has_ext ? ext(i, d) : Real(0);
          T(i, d) = 0;
        }
      });
  if (opt_.drag && !implicit) add_drag_forces(P_, ip_.viscosity, flow);
  links_.ensure(static_cast<int>(nl_.neighbors.extent(0)));
  const PairForceStats ps = compute_pair_forces(P_, nl_, C_, ip_, dt_history, true, links_);
  const WallForceStats ws = compute_wall_forces(P_, C_, ip_, dt_history, true, wall_lub_);
  if (!implicit) {
    // The same links, explicitly, with the rate bound that decides whether
    // an explicit step can integrate them.
    const Real visc = opt_.drag ? ip_.viscosity : Real(0);
    const ExplicitLinkResult lr = add_link_forces_explicitly(
        P_, ImplicitHydrodynamics::make_operator(P_, nl_, links_, wall_lub_, visc, opt_.dt));
    if (opt_.explicit_rate_guard && lr.max_rate * opt_.dt > Real(2)) throw_rate_guard(lr.max_rate, lr.particle);
  }
  st.max_overlap_ratio = ps.max_overlap_ratio > ws.max_penetration_ratio ? ps.max_overlap_ratio : ws.max_penetration_ratio;
  st.upper_wall_force_x = ws.upper_wall_force_x;
  st.wall_contacts = ws.wall_contacts;
  if (ps.overflow) throw InstabilityError("a particle has more than " + std::to_string(kMaxContacts) +
                                          " contacts: overlaps are far too large; reduce time.dt");
}

void TimeStepper::throw_rate_guard(Real rate, int particle) const {
  std::ostringstream msg;
  msg << "unstable run: the lubrication and drag damping rate at particle " << particle << " is " << rate
      << " 1/s, so the explicit step dt = " << opt_.dt << " s has rate*dt = " << rate * opt_.dt
      << " > 2 (the stability limit of an explicit damping update) at step " << step_
      << ". Use time.integrator = \"implicit\" or reduce time.dt below " << 2 / rate << " s.";
  throw InstabilityError(msg.str());
}

StepStats TimeStepper::step(const FlowAtParticles& flow) {
  const bool rebuild = opt_.rebuild_every > 0 ? (step_ % opt_.rebuild_every == 0) : nl_.needs_rebuild(P_);
  if (rebuild && step_ > 0) nl_.build(P_);
  StepStats st;
  const Real dt = opt_.dt;
  auto x = P_.x;
  auto v = P_.v;
  auto om = P_.omega;
  auto F = P_.force;
  auto T = P_.torque;
  auto mass = P_.mass;
  auto inertia = P_.inertia;
  const Box box{ip_.box};

  if (opt_.integrator == Integrator::Implicit) {
    compute_forces(flow, dt, true, st);
    FlowAtParticles fl = flow;
    if (!opt_.drag) fl.prescribed = true, fl.shear_rate = 0;
    const Real visc = opt_.drag ? ip_.viscosity : Real(0);
    const ImplicitSolveResult r = implicit_.solve(P_, nl_, links_, wall_lub_, visc, fl, dt, opt_.implicit_tolerance,
                                                  opt_.implicit_iterations);
    st.cg_iterations = r.iterations;
    st.cg_relative_residual = r.relative_residual;
    if (!r.converged && r.relative_residual > opt_.implicit_fail_residual) {
      std::ostringstream msg;
      msg << "unstable run: the implicit solve stopped after " << r.iterations << " iterations (time.implicit_iterations)"
          << " at relative residual " << r.relative_residual << " at step " << step_
          << ". Raise time.implicit_iterations or reduce time.dt (now " << dt << " s).";
      throw InstabilityError(msg.str());
    }
    Kokkos::parallel_for(
        "coagflow::drift", Kokkos::RangePolicy<ExecSpace>(0, P_.n), KOKKOS_LAMBDA(int i) {
          x(i, 0) = box.wrap_position(x(i, 0) + dt * v(i, 0));
          x(i, 1) += dt * v(i, 1);
          x(i, 2) = box.wrap_position(x(i, 2) + dt * v(i, 2));
        });
  } else {
    // Velocity Verlet: kick with F(t), drift, forces at t+dt with the
    // half-step velocity, kick again.
    if (!have_forces_) compute_forces(flow, 0, false, st);
    Kokkos::parallel_for(
        "coagflow::kick_drift", Kokkos::RangePolicy<ExecSpace>(0, P_.n), KOKKOS_LAMBDA(int i) {
          const Real hm = Real(0.5) * dt / mass(i), hI = Real(0.5) * dt / inertia(i);
          for (int d = 0; d < 3; ++d) {
            v(i, d) += hm * F(i, d);
            om(i, d) += hI * T(i, d);
          }
          x(i, 0) = box.wrap_position(x(i, 0) + dt * v(i, 0));
          x(i, 1) += dt * v(i, 1);
          x(i, 2) = box.wrap_position(x(i, 2) + dt * v(i, 2));
        });
    compute_forces(flow, dt, false, st);
    Kokkos::parallel_for(
        "coagflow::kick", Kokkos::RangePolicy<ExecSpace>(0, P_.n), KOKKOS_LAMBDA(int i) {
          const Real hm = Real(0.5) * dt / mass(i), hI = Real(0.5) * dt / inertia(i);
          for (int d = 0; d < 3; ++d) {
            v(i, d) += hm * F(i, d);
            om(i, d) += hI * T(i, d);
          }
        });
    have_forces_ = true;
  }
  ++step_;
  check_stability(st);
  return st;
}

void TimeStepper::check_stability(const StepStats& s) const {
  auto x = P_.x;
  auto v = P_.v;
  auto om = P_.omega;
  auto R = P_.radius;
  const Real L = ip_.box, vmax = opt_.speed_limit;
  // Code of the first failure found: 1 NaN, 2 through a wall, 3 too fast.
  using MinLoc = Kokkos::MinLoc<int, int>;
  typename MinLoc::value_type worst;
  Kokkos::parallel_reduce(
      "coagflow::stability_guard", Kokkos::RangePolicy<ExecSpace>(0, P_.n),
      KOKKOS_LAMBDA(int i, typename MinLoc::value_type& w) {
        int code = 0;
        Real s2 = 0;
        bool finite = true;
        for (int d = 0; d < 3; ++d) {
          finite = finite && math::isfinite(x(i, d)) && math::isfinite(v(i, d)) && math::isfinite(om(i, d));
          s2 += v(i, d) * v(i, d);
        }
        if (!finite) code = 1;
        else if (x(i, 1) < 0 || x(i, 1) > L) code = 2;
        else if (s2 > vmax * vmax) code = 3;
        const int key = code == 0 ? 1000 : code;
        if (key < w.val) { w.val = key; w.loc = i; }
      },
      MinLoc(worst));
  if (worst.val == 1000 && !(s.max_overlap_ratio > opt_.max_overlap)) return;

  // Failure: the message (built only now) says what, when, where and what to change.
  const double dt = opt_.dt;
  std::ostringstream advice;
  advice << " at step " << step_ << " (t = " << step_ * dt << " s). Reduce time.dt (now " << dt << " s)"
         << (opt_.integrator == Integrator::Explicit ? " or use time.integrator = \"implicit\"" : "")
         << "; `coagflow check` prints the largest stable step.";
  std::ostringstream msg;
  if (worst.val < 1000) {
    const int i = worst.loc;
    auto hx = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), Kokkos::subview(x, i, Kokkos::ALL()));
    auto hv = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), Kokkos::subview(v, i, Kokkos::ALL()));
    msg << "unstable run: particle " << i;
    if (worst.val == 1) msg << " has a non-finite position or velocity";
    if (worst.val == 2) msg << " went through a wall";
    if (worst.val == 3) msg << " moves faster than the guard's limit of " << vmax << " m/s (kinetic energy blow-up)";
    msg << " (y = " << hx(1) << " m of L = " << L << " m, v = (" << hv(0) << ", " << hv(1) << ", " << hv(2)
        << ") m/s)";
  } else {
    msg << "unstable run: an overlap reached " << s.max_overlap_ratio << " R (the guard allows time.max_overlap = "
        << opt_.max_overlap << " R)";
  }
  throw InstabilityError(msg.str() + advice.str());
}

}  // namespace coagflow
