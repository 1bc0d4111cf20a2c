#pragma once
// Turns a scene into the scalar parameters the force kernels take: moduli,
// the DLVO-to-JKR join gap h0, cut-offs, and the reach of all pair laws.
#include "core/scene.hpp"
#include "kernels/interaction_params.hpp"

namespace coagflow {

// box: the box edge L (m); mean_radius: the radius h0 and the cut-offs are
// solved for (PHYSICS.md: "solve once per pair type at set-up"; for a
// polydisperse scene the mean pair stands for all pairs [choice]).
InteractionParams make_interaction_params(const Scene& s, double box, double mean_radius);

}  // namespace coagflow
