#pragma once
// Whether a step resolves a collision: in one step the shear moves a
// touching neighbour by 2 G Rp dt across the attraction's range, the join
// gap h0 of van der Waals and the JKR contact. Beyond about half of h0 a
// pair crosses it in a step or two and when it is captured is decided
// coarsely: at the paper's values (h0 = 1.6 nm) 2 G Rp dt = 0.5 and 0.8 nm
// kept every measure inside the seed spread, 1.0 nm moved t_c by 7 % and
// 1.6 nm one seed's by 22 % (perf/RESULTS.md §4.12), all at
// gamma = 0.1 mJ/m^2. At 0.3 mJ/m^2 (h0 = 0.93 nm at Rp = 400 nm) 0.16 and
// 0.32 nm kept every measure inside the seed spread (study/README.md, "The
// step"); that the bound scales with h0 is otherwise an assumption.
#include <string>

#include "core/scene/scene.hpp"
#include "kernels/laws/interaction_params.hpp"

namespace coagflow {

// 2 G Rp dt (m): how far the shear moves a touching neighbour in a step.
double shear_step(const Scene& s);

// The largest step that keeps shear_step at half the pair's join gap h0,
// h0 / (4 G Rp); 0 where nothing bounds it (no adhesion, or no shear).
double resolving_step(const Scene& s, const InteractionParams& ip);

// A warning ("" if none) where shear_step exceeds half the pair's
// join gap h0 (adhesive pairs only: without adhesion there is no capture to
// resolve), with the step that would keep it there.
std::string shear_step_warning(const Scene& s, const InteractionParams& ip);

}  // namespace coagflow
