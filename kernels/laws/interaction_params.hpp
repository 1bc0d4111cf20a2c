#pragma once
// Everything the force kernels need, as plain scalars passed by value into
// the kernels (no pointers, no host objects). Built once from the scene by
// make_interaction_params (kernels/interaction_setup.cpp).
#include "core/types.hpp"
#include "kernels/laws/electrostatic.hpp"
#include "kernels/laws/hydration.hpp"
#include "kernels/laws/jkr.hpp"
#include "kernels/laws/lubrication.hpp"

namespace coagflow {

struct PairLawParams {
  Real hamaker = 0;            // A_H, J
  law::DoubleLayerParams double_layer{0, 1};
  bool double_layer_on = false;
  // Whether the implicit-stiff integrator puts the double layer's restoring
  // stiffness k into the solve (as k dt). Not with Brownian motion: there
  // it damps thermal and drift motion alike by 1/(1 + k dt/c), which lowers
  // the temperature a barrier sees by that factor and its crossing rate by
  // ~exp(-(k dt/c) U_max/kT) (13 % at W = 127, docs/physics.md §10); the
  // Brownian step, short to resolve the Debye length, keeps k dt/c small.
  bool double_layer_in_solve = true;
  Real surface_energy = 0;     // gamma
  Real Estar = 0, Gstar = 0;   // pair moduli
  bool adhesive = true;        // gamma > 0: JKR; else Hertz with vdW at h_min
  Real h0 = 0;                 // vdW regularisation gap (JKR join, or h_min without adhesion)
  Real dlvo_cutoff_gap = 0;    // beyond this surface gap DLVO is zero
  Real restitution = 0.5;
  Real damping_prefactor = 0;  // sqrt(2) alpha(restitution), law::damping_prefactor
  bool damping = true, sliding = true, rolling = true, twisting = true;
  Real friction = 0.5, rolling_angle = 0.785398;
  // JKR scales of the scene's nominal pair (R* = uniform_rstar), so that
  // monodisperse scenes skip the cube root of jkr_scales in every contact.
  Real uniform_rstar = -1;
  law::JkrScales uniform_jkr{0, 0, 0};
  KOKKOS_INLINE_FUNCTION law::JkrScales jkr_scales_for(Real Rstar) const {
    return Rstar == uniform_rstar ? uniform_jkr : law::jkr_scales(surface_energy, Rstar, Estar);
  }
};

struct WallLawParams {
  bool lower_adhesive = false;
  law::HydrationParams hydration{2e8, 3e-10};
  Real hamaker = 0, surface_energy = 0, Estar = 0, Gstar = 0;
  Real h0 = 0;                 // vdW regularisation gap at the adhesive wall
  Real dlvo_cutoff_gap = 0;
  Real hydration_cutoff_gap = 0;
  Real wall_speed = 0;         // upper wall velocity U = G L (+x)
};

struct InteractionParams {
  PairLawParams pair;
  WallLawParams wall;
  bool lubrication = true, lubrication_tangential = false;
  law::LubricationParams lub{1e-3, 0.01, 0.5};
  Real viscosity = 1e-3;
  Real shear_rate = 0;
  // Brownian motion (kernels/brownian_forces.hpp): kT in J, 0 = off; the
  // random numbers are keyed by this seed (the scene's).
  Real brownian_kT = 0;
  unsigned long long brownian_seed = 0;
  PosReal box = 0;
  // Largest surface gap at which any pair force acts: max(DLVO, lubrication window, deltaC).
  Real pair_reach_gap = 0;
  // Largest gap to a wall at which any wall law acts: hydration, DLVO,
  // lubrication window, the JKR break distance.
  Real wall_reach_gap = 0;
};

}  // namespace coagflow
