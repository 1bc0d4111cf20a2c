// Scene files: defaults, rejection of bad scenes with a message naming the
// key, --set overrides, round trips, and the derived scales of docs/physics.md §8.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "core/derived.hpp"
#include "core/scene/scene_io.hpp"
#include "drivers/scene_file.hpp"
#include "scratch_path.hpp"

namespace fs = std::filesystem;
using namespace coagflow;

namespace {

constexpr double kPi = 3.14159265358979323846;

// The message of the SceneError that parsing `text` throws ("" if none).
std::string error_of(const std::string& text, const std::vector<std::string>& overrides = {}) {
  try {
    parse_scene_string(text, "bad.toml", overrides);
  } catch (const SceneError& e) {
    return e.what();
  }
  return "";
}

fs::path fresh_dir(const std::string& name) {
  const fs::path dir = coagflow::testing::scratch_path("scene_io_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

void write_file(const fs::path& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
}

std::string read_file(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream buf;
  buf << in.rdbuf();
  return buf.str();
}

}  // namespace

TEST(SceneIo, EmptySceneGivesEveryDefault) {
  const Scene defaults{};
  EXPECT_TRUE(scene_differences(parse_scene_string("", "empty.toml"), defaults).empty());
  EXPECT_TRUE(scene_differences(load_scene(""), defaults).empty());
  // Empty sections and comments change nothing either.
  const Scene commented = parse_scene_string("# nothing\n[scene]\n[particles]\n[time]\n", "c.toml");
  EXPECT_TRUE(scene_differences(commented, defaults).empty());
  EXPECT_NO_THROW(validate_scene(defaults));
}

TEST(SceneIo, ScenesDifferenceNamesTheKey) {
  Scene a, b;
  b.walls.lower = "adhesive";
  b.time.max_steps = 7;
  const auto diff = scene_differences(a, b);
  ASSERT_EQ(diff.size(), 2u);
  EXPECT_EQ(diff[0], "walls.lower");
  EXPECT_EQ(diff[1], "time.max_steps");
}

TEST(SceneIo, ValuesFromTheFileAreRead) {
  const Scene s = parse_scene_string(
      "[scene]\nn_particles = 2e3\n[particles]\nradius = 4e-7\nsurface_energy = 3e-4\n"
      "[walls]\nlower = \"adhesive\"\n[flow]\nshear_rate = 80000\ncoupling = \"two-way\"\n"
      "[lubrication]\ntangential = true\n[time]\nmax_steps = 12\n",
      "ok.toml");
  EXPECT_EQ(s.scene.n_particles, 2000);  // an integral float is accepted for an integer key
  EXPECT_DOUBLE_EQ(s.particles.radius, 4e-7);
  EXPECT_DOUBLE_EQ(s.particles.surface_energy, 3e-4);
  EXPECT_EQ(s.walls.lower, "adhesive");
  EXPECT_DOUBLE_EQ(s.flow.shear_rate, 8e4);  // an integer is accepted for a float key
  EXPECT_EQ(s.flow.coupling, "two-way");
  EXPECT_TRUE(s.lubrication.tangential);
  EXPECT_EQ(s.time.max_steps, 12);
  EXPECT_EQ(s.source, "ok.toml");
}

struct BadScene {
  const char* text;
  const char* key;     // must appear in the message
  const char* detail;  // and so must this
};

TEST(SceneIo, MalformedScenesAreRejectedNamingTheKey) {
  const BadScene cases[] = {
      {"[particles]\nradus = 1e-7\n", "particles.radus", "did you mean 'particles.radius'?"},
      {"[flow]\neps_in = 0.02\n", "flow.eps_in", "did you mean 'lubrication.eps_in'?"},
      {"[partcles]\nradius = 1e-7\n", "partcles.radius", "did you mean 'particles.radius'?"},
      {"radius = 1e-7\n", "'radius'", "did you mean 'particles.radius'?"},
      {"[particles]\nfrobnicate = 1\n", "particles.frobnicate", "[particles] has:"},
      {"[particles.extra]\nx = 1\n", "particles.extra", "unknown key"},
      {"[scene]\nn_particles = \"many\"\n", "scene.n_particles", "must be an integer"},
      {"[scene]\nn_particles = 10.5\n", "scene.n_particles", "must be an integer"},
      {"[particles]\nradius = \"big\"\n", "particles.radius", "must be a number, not a string"},
      {"[lubrication]\nenabled = 1\n", "lubrication.enabled", "must be true or false"},
      {"[walls]\nlower = 3\n", "walls.lower", "must be a string"},
      {"[scene]\nvolume_fraction = 0.7\n", "scene.volume_fraction", "0.64"},
      {"[scene]\nvolume_fraction = 0\n", "scene.volume_fraction", "(0, 0.64]"},
      {"[scene]\nn_particles = 0\n", "scene.n_particles", "from 1 to 1e8"},
      {"[particles]\nradius = -1e-7\n", "particles.radius", "(0, 1e-3] m"},
      {"[particles]\npoisson_ratio = 0.5\n", "particles.poisson_ratio", "(-1, 0.5)"},
      {"[particles]\nrestitution = 0\n", "particles.restitution", "(0, 1]"},
      {"[particles]\nrolling_angle = 2.0\n", "particles.rolling_angle", "pi/2"},
      {"[particles]\nrelative_permittivity = 0.5\n", "particles.relative_permittivity", ">= 1"},
      {"[particles]\nhamaker = nan\n", "particles.hamaker", "finite"},
      {"[particles]\ndlvo_cutoff = 0.2\n", "particles.dlvo_cutoff", "(0, 0.1]"},
      {"[walls]\nlower = \"sticky\"\n", "walls.lower", "\"adhesive\""},
      {"[flow]\ncoupling = \"both\"\n", "flow.coupling", "\"two-way\""},
      {"[flow]\nshear_rate = -1\n", "flow.shear_rate", ">= 0"},
      {"[flow]\ncell_size = 20\n", "flow.cell_size", "need >= 4"},
      {"[flow]\nkernel_width = 4\n", "flow.kernel_width", "(0, 3.5]"},
      {"[time]\nintegrator = \"rk4\"\n", "time.integrator", "\"explicit\""},
      {"[time]\ndt = 0\n", "time.dt", "> 0"},
      {"[time]\nend_tGphi = 0\n", "time.end_tGphi", "both 0"},
      {"[scene]\nbox = 1e-7\n", "scene.box", "must hold a particle"},
      {"[scene]\nbox = 2e-6\n", "scene.box", "0.64"},
      {"[scene]\nbox = 8e-6\nvolume_fraction = 0.2\n", "scene.volume_fraction", "is set by scene.box"},
      {"[lubrication]\neps_in = 0.5\n", "lubrication.eps_in", "< lubrication.eps_out"},
      {"[lubrication]\neps_in = 0.7\neps_out = 0.6\n", "lubrication.eps_in", "< lubrication.eps_out"},
      {"[lubrication]\neps_out = 1.5\n", "lubrication.eps_out", "<= 1"},
      {"[lubrication]\npair_normal = \"oseen\"\n", "lubrication.pair_normal", "\"honig\""},
      {"[lubrication]\nhonig_reach = 0.5\n", "lubrication.honig_reach", "[1, 50]"},
      {"[flow]\npressure_force = true\nviscous_form = \"paper\"\n", "flow.pressure_force", "\"suspension\" or \"flux\""},
      {"[scene]\npositions = \"/nonexistent/coagflow/positions.csv\"\n", "scene.positions", "file not found"},
      {"[scene]\nradius_spread = 0.6\n", "scene.radius_spread", "[0, 0.5]"},
      {"[output]\nsteady_window = 0\n", "output.steady_window", "(0, 1]"},
      {"[particles]\nionic_strength = 0.01\ndebye_length = 1e-8\n", "particles.debye_length",
       "set by particles.ionic_strength"},
      {"[time]\nend_time = 0\n[flow]\nshear_rate = 0\n", "time.end_tGphi", "flow.shear_rate = 0"},
      {"[flow]\ncoupling = \"two-way\"\nshear_rate = 1e9\n", "time.dt", "fluid step"},
  };
  for (const BadScene& c : cases) {
    const std::string msg = error_of(c.text);
    SCOPED_TRACE(c.text);
    ASSERT_FALSE(msg.empty()) << "accepted";
    EXPECT_NE(msg.find(c.key), std::string::npos) << msg;
    EXPECT_NE(msg.find(c.detail), std::string::npos) << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << "not one line: " << msg;
    EXPECT_EQ(msg.rfind("bad.toml", 0), 0u) << msg;
  }
}

TEST(SceneIo, MessageNamesFileLineKeyValueAndRange) {
  EXPECT_EQ(error_of("[scene]\nvolume_fraction = 0.7\n"),
            "bad.toml:2: key 'scene.volume_fraction' = 0.7: must be in (0, 0.64] "
            "(random close packing; random placement above ~0.5 may fail)");
  const std::string syntax = error_of("[scene\nn_particles = 3\n");
  EXPECT_EQ(syntax.rfind("bad.toml:1:", 0), 0u) << syntax;
  EXPECT_NE(syntax.find("TOML syntax error"), std::string::npos) << syntax;
}

TEST(SceneIo, OverridesSetValues) {
  const Scene s = parse_scene_string("[particles]\nradius = 2e-7\n", "base.toml",
                                     {"particles.radius=3e-7", "walls.lower=adhesive", "flow.coupling=\"two-way\"",
                                      "time.max_steps = 100", "lubrication.enabled=false", "scene.n_particles=1000",
                                      "flow.shear_rate=200000", "particles.radius=4e-7"});
  EXPECT_DOUBLE_EQ(s.particles.radius, 4e-7);  // applied in order, after the file
  EXPECT_EQ(s.walls.lower, "adhesive");
  EXPECT_EQ(s.flow.coupling, "two-way");
  EXPECT_EQ(s.time.max_steps, 100);
  EXPECT_FALSE(s.lubrication.enabled);
  EXPECT_EQ(s.scene.n_particles, 1000);
  EXPECT_DOUBLE_EQ(s.flow.shear_rate, 2e5);
  const Scene q = load_scene("", {"walls.lower='adhesive'"});
  EXPECT_EQ(q.walls.lower, "adhesive");
}

TEST(SceneIo, BadOverridesAreRejectedNamingTheOverride) {
  struct Case {
    const char* override_text;
    const char* detail;
  };
  const Case cases[] = {
      {"particles.radius", "malformed"},
      {"radius=1e-7", "malformed"},
      {"particles.=1", "malformed"},
      {"a.b.c=1", "malformed"},
      {"particles.radius=", "no value"},
      {"particles.radios=1e-7", "did you mean 'particles.radius'?"},
      {"particle.radius=1e-7", "did you mean 'particles.radius'?"},
      {"particles.radius=abc", "must be a number"},
      {"particles.radius=-1e-7", "(0, 1e-3] m"},
      {"walls.lower=sticky", "\"adhesive\""},
  };
  for (const Case& c : cases) {
    const std::string msg = error_of("", {c.override_text});
    SCOPED_TRACE(c.override_text);
    ASSERT_FALSE(msg.empty()) << "accepted";
    EXPECT_NE(msg.find(std::string("--set '") + c.override_text + "'"), std::string::npos) << msg;
    EXPECT_NE(msg.find(c.detail), std::string::npos) << msg;
  }
}

TEST(SceneIo, BoxSetsTheVolumeFraction) {
  const Scene s = parse_scene_string("[scene]\nbox = 8e-6\n", "box.toml");
  const double phi = 5000 * (4.0 / 3.0) * kPi * std::pow(125e-9, 3) / std::pow(8e-6, 3);
  EXPECT_NEAR(s.scene.volume_fraction, phi, 1e-12 * phi);
  EXPECT_DOUBLE_EQ(box_length(s), 8e-6);
  // Giving the same phi explicitly is consistent, and so accepted.
  char given[64];
  std::snprintf(given, sizeof given, "%.17g", phi);
  const Scene t = parse_scene_string(std::string("[scene]\nbox = 8e-6\nvolume_fraction = ") + given + "\n", "b.toml");
  EXPECT_DOUBLE_EQ(t.scene.volume_fraction, s.scene.volume_fraction);
  // Without box, L follows from N and phi.
  const Scene d = load_scene("");
  EXPECT_NEAR(box_length(d), std::cbrt(5000 * (4.0 / 3.0) * kPi * std::pow(125e-9, 3) / 0.09), 1e-18);
}

TEST(SceneIo, IonicStrengthSetsTheDebyeLength) {
  const Scene s = load_scene("", {"particles.ionic_strength=0.01"});
  EXPECT_NEAR(s.particles.debye_length, 3.04e-9, 1e-15);
}

TEST(SceneIo, PositionsAreRelativeToTheSceneFile) {
  const fs::path dir = fresh_dir("positions");
  write_file(dir / "pos.csv", "x,y,z\n1e-6,1e-6,1e-6\n");
  write_file(dir / "scene.toml", "[scene]\nn_particles = 100\npositions = \"pos.csv\"\n");
  const Scene s = load_scene((dir / "scene.toml").string());
  EXPECT_TRUE(fs::path(s.scene.positions).is_absolute());
  EXPECT_TRUE(fs::equivalent(s.scene.positions, dir / "pos.csv"));
  write_file(dir / "missing.toml", "[scene]\npositions = \"nope.csv\"\n");
  try {
    load_scene((dir / "missing.toml").string());
    FAIL() << "a missing positions file was accepted";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("scene.positions"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

TEST(SceneIo, MissingSceneFileIsASceneError) {
  EXPECT_THROW(load_scene("/nonexistent/coagflow/scene.toml"), SceneError);
}

TEST(SceneIo, ResolvedSceneRoundTrips) {
  const fs::path dir = fresh_dir("roundtrip");
  const fs::path positions = dir / "pos \"quoted\" \\ file.csv";
  write_file(positions, "0,0,0\n");
  Scene s;
  s.source = "code";
  s.scene.n_particles = 777;
  s.scene.box = 6.5e-6;
  s.scene.seed = 1234567890123LL;
  s.scene.positions = positions.string();
  s.particles.radius = 1e-7 / 3;          // needs all 17 digits
  s.particles.surface_energy = 0.1 + 0.2; // likewise
  s.particles.ionic_strength = 0.02;
  s.particles.surface_potential = -0.025;
  s.particles.twisting = false;
  s.walls.lower = "adhesive";
  s.flow.shear_rate = kPi * 1e5;
  s.flow.coupling = "two-way";
  s.lubrication.tangential = true;
  s.time.integrator = "explicit";
  s.time.end_time = 1e-7;
  s.time.max_steps = 5;
  s.time.rebuild_every = 3;
  s.output.progress = false;
  // The smallest normal double (subnormal results are flushed to zero in the
  // program and the tests: core/subnormals.hpp).
  s.flow.solver_tolerance = 2.2250738585072014e-308;
  s.time.end_tGphi = 123456789.125;
  s.output.interval_tGphi = 12345.0;
  s.output.checkpoint_interval_s = 1e5;
  resolve_scene(s);
  ASSERT_NO_THROW(validate_scene(s));
  const std::string text = scene_to_toml(s);
  const Scene back = parse_scene_string(text, "back.toml");
  const auto diff = scene_differences(s, back);
  EXPECT_TRUE(diff.empty()) << diff.front() << "\n" << text;
  EXPECT_EQ(scene_to_toml(back), text);
  // Every key is written.
  for (const std::string& key : scene_keys()) {
    const std::string name = key.substr(key.find('.') + 1);
    EXPECT_NE(text.find("\n" + name + " = "), std::string::npos) << key;
  }
  // The defaults round-trip too.
  const Scene defaults{};
  EXPECT_TRUE(scene_differences(parse_scene_string(scene_to_toml(defaults), "d.toml"), defaults).empty());
  fs::remove_all(dir);
}

// docs/physics.md §8 at the defaults (Rp = 125 nm, gamma = 0.1 mJ m^-2).
TEST(DerivedScales, MatchPhysicsSection8AtTheDefaults) {
  const DerivedScales d = derive_scales(load_scene(""));
  EXPECT_NEAR(d.mass, 8.2e-18, 0.05e-18);
  EXPECT_NEAR(d.pair.a0, 2.37e-9, 0.005e-9);
  EXPECT_NEAR(d.pair.delta_c, 0.025e-9, 0.0005e-9);
  EXPECT_NEAR(d.pair.F_C, 5.9e-11, 0.05e-11);
  EXPECT_NEAR(d.pair.period, 8e-9, 0.5e-9);
  EXPECT_NEAR(d.hydration_stiffness, 79, 0.5);
  EXPECT_NEAR(d.hydration_period, 2e-9, 0.5e-9);
  EXPECT_NEAR(d.stokes_relaxation, 3.5e-9, 0.05e-9);
  EXPECT_NEAR(d.rotational_relaxation, 1e-9, 0.05e-9);
  EXPECT_NEAR(d.lubrication_rate_pair, 1.5e10, 0.05e10);
  // §8 quotes 2.9e10 for the wall; that is the resistance without the
  // eps_out subtraction (2.91e10). With it, as §5 prescribes, it is 2.84e10.
  EXPECT_NEAR(d.lubrication_rate_wall, 2.84e10, 0.005e10);
  const double unsubtracted = 6 * kPi * 1e-3 * 125e-9 * scales::lubrication_X_sphere_wall(0.01) / d.mass;
  EXPECT_NEAR(unsubtracted, 2.9e10, 0.05e10);

  const double L = std::cbrt(5000 * (4.0 / 3.0) * kPi * std::pow(125e-9, 3) / 0.09);
  EXPECT_NEAR(d.L, L, 1e-12 * L);
  EXPECT_EQ(d.cells, 24);
  EXPECT_NEAR(d.dx / 125e-9, 2.563, 0.0005);
  EXPECT_NEAR(d.viscous_explicit_limit, 1.7e-8, 0.05e-8);  // docs/physics.md §4
  EXPECT_NEAR(d.debye_length, 10e-9, 1e-18);
  EXPECT_NEAR(d.fluid_dt, 1e-7, 1e-20);
  EXPECT_EQ(d.particle_steps_per_fluid_step, 1000);
  // Box Reynolds number ~60 at G = 1e6 (docs/physics.md §4).
  const DerivedScales fast = derive_scales(load_scene("", {"flow.shear_rate=1e6"}));
  EXPECT_NEAR(fast.reynolds_box, 59, 1);
  // End of the base case: t G phi = 3.57 at G = 1e5.
  EXPECT_NEAR(d.end_time, 3.57 / (1e5 * 0.09), 1e-12);
  EXPECT_NE(format_scales(d).find("box edge L"), std::string::npos);
  EXPECT_EQ(format_scales(d).find("nan"), std::string::npos);
}

TEST(DerivedScales, JkrZeroLoadIsTheEquilibriumContact) {
  // At x = a/a0 = 1 eq. 17 gives F = 0, and eq. 15 gives the zero-load
  // overlap (2/3) 6^(1/3) delta_C of docs/physics.md §6.
  const DerivedScales d = derive_scales(load_scene(""));
  const double x = 1.0;
  EXPECT_NEAR(4 * x * x * x - 4 * std::pow(x, 1.5), 0.0, 1e-15);
  EXPECT_NEAR(std::cbrt(6.0) * (2 * x * x - (4.0 / 3.0) * std::sqrt(x)), 1.2114, 1e-4);
  EXPECT_NEAR(d.pair.k_N, (4.0 / 3.0) * d.pair.E_star * d.pair.a0, 1e-12 * d.pair.k_N);
  // No adhesion: a Hertz estimate, finite and stiffer for a larger Hamaker constant.
  const DerivedScales hertz = derive_scales(load_scene("", {"particles.surface_energy=0"}));
  const DerivedScales hertz2 = derive_scales(load_scene("", {"particles.surface_energy=0", "particles.hamaker=1e-19"}));
  EXPECT_EQ(hertz.pair.a0, 0.0);
  EXPECT_TRUE(std::isfinite(hertz.pair.period));
  EXPECT_GT(hertz2.pair.k_N, hertz.pair.k_N);
}

TEST(DerivedScales, SmallestStepIsTheMinimum) {
  const StepCandidate c[] = {{"a", 3.0}, {"b", 1.0}, {"c", 2.0}, {"off", scales::infinity}, {"zero", 0.0}};
  std::string which;
  EXPECT_EQ(smallest_step(c, 5, &which), 1.0);
  EXPECT_EQ(which, "b");
  const StepCandidate none[] = {{"off", scales::infinity}};
  EXPECT_TRUE(std::isinf(smallest_step(none, 1, &which)));
  EXPECT_TRUE(which.empty());
}

TEST(DerivedScales, StepBeyondTheStabilityBoundIsWarned) {
  const Scene defaults = load_scene("");
  EXPECT_EQ(step_size_warning(defaults, derive_scales(defaults)), "");  // implicit, dt 1e-10 < T/pi = 6.5e-10
  // The fast preset's 4e-10 s is fine at 125 nm and too large at 50 nm
  // (the hydration period scales with Rp).
  const Scene fast125 = load_scene("", {"time.dt=4e-10"});
  EXPECT_EQ(step_size_warning(fast125, derive_scales(fast125)), "");
  const Scene fast50 = load_scene("", {"time.dt=4e-10", "particles.radius=50e-9"});
  const DerivedScales d50 = derive_scales(fast50);
  const std::string w = step_size_warning(fast50, d50);
  EXPECT_NE(w.find("time.dt"), std::string::npos) << w;
  EXPECT_NE(w.find("hydration"), std::string::npos) << w;
  EXPECT_GT(4e-10, d50.dt_bound_implicit);
  // Explicit at the paper's step: the wall lubrication rate sets the bound.
  const Scene expl = load_scene("", {"time.integrator=\"explicit\""});
  const std::string we = step_size_warning(expl, derive_scales(expl));
  EXPECT_NE(we.find("explicit"), std::string::npos) << we;
  EXPECT_NE(we.find("lubrication"), std::string::npos) << we;
}

TEST(DerivedScales, ImplicitStiffIsBoundedOnlyByTheExplicitTangentialLubrication) {
  // docs/integrators.md: with every contact spring and damper in the solve,
  // nothing in the contact laws bounds the implicit-stiff step (no warning
  // even at 1e-8 s); with tangential lubrication on, its explicit damping
  // of a 12-bond particle's spin does: (eta - c_r) dt < 2 I with eta =
  // 16 R^2 c_t, c_t = pi eta_f R ln(eps_out/eps_in).
  const Scene s = load_scene("", {"time.integrator=\"implicit-stiff\"", "time.dt=1e-8"});
  const DerivedScales d = derive_scales(s);
  EXPECT_FALSE(std::isfinite(d.dt_stable_stiff));
  EXPECT_NE(d.stiff_limit_by.find("every contact spring"), std::string::npos) << d.stiff_limit_by;
  EXPECT_NE(format_scales(d).find("stability bound, implicit-stiff"), std::string::npos);
  EXPECT_EQ(step_size_warning(s, d), "");

  const Scene t = load_scene("", {"time.integrator=\"implicit-stiff\"", "lubrication.tangential=true"});
  const DerivedScales dt_ = derive_scales(t);
  const double R = t.particles.radius, eta = t.flow.viscosity;
  const double c_t = kPi * eta * R * std::log(t.lubrication.eps_out / t.lubrication.eps_in);
  const double c_r = kPi * eta * 8 * R * R * R;
  EXPECT_NEAR(dt_.dt_stable_stiff, 2 * dt_.inertia / (16 * R * R * c_t - c_r), 1e-9 * dt_.dt_stable_stiff);
  EXPECT_NEAR(dt_.dt_stable_stiff, 3.0e-10, 0.1e-10) << "at the paper's values";
  EXPECT_EQ(step_size_warning(t, dt_), "") << "the paper's step is below it";
  const Scene big = load_scene("", {"time.integrator=\"implicit-stiff\"", "lubrication.tangential=true", "time.dt=1e-9"});
  const std::string w = step_size_warning(big, derive_scales(big));
  EXPECT_NE(w.find("implicit-stiff"), std::string::npos) << w;
  EXPECT_NE(w.find("tangential lubrication"), std::string::npos) << w;
}

TEST(DerivedScales, FloatPositionsAreWarnedAboutDoubleOnesAreNot) {
  const Scene base = load_scene("");
  const DerivedScales d = derive_scales(base);
  EXPECT_EQ(position_precision_warning(base, d, std::numeric_limits<double>::epsilon()), "");
  // Float at the base case: L eps = 9.2e-13 m against G Rp dt = 1.25e-12 m.
  const std::string w = position_precision_warning(base, d, std::numeric_limits<float>::epsilon());
  EXPECT_NE(w.find("mixed"), std::string::npos) << w;
  // Float is fine only where a near-wall particle moves > 100 quanta a step.
  const Scene fast_shear = load_scene("", {"flow.shear_rate=1e7"});
  EXPECT_EQ(position_precision_warning(fast_shear, derive_scales(fast_shear), std::numeric_limits<float>::epsilon()), "");
  // Without shear there is nothing to resolve: no warning, in any precision
  // (it once fired for every scene at rest, double included).
  const Scene at_rest = load_scene("", {"flow.shear_rate=0", "time.end_time=1e-6"});
  EXPECT_EQ(position_precision_warning(at_rest, derive_scales(at_rest), std::numeric_limits<double>::epsilon()), "");
  EXPECT_EQ(position_precision_warning(at_rest, derive_scales(at_rest), std::numeric_limits<float>::epsilon()), "");
}

TEST(DerivedScales, ExplicitStepIsSetByTheFastestProcess) {
  // Defaults: the wall lubrication is the fastest rate.
  const DerivedScales d = derive_scales(load_scene(""));
  const double candidates[] = {0.1 * d.pair.period, 0.1 * d.hydration_period, 2 / d.lubrication_rate_pair,
                               2 / d.lubrication_rate_wall, 2 * d.stokes_relaxation, 2 * d.rotational_relaxation};
  for (double c : candidates) EXPECT_LE(d.dt_stable_explicit, c);
  EXPECT_DOUBLE_EQ(d.dt_stable_explicit, 2 / d.lubrication_rate_wall);
  EXPECT_NE(d.explicit_limit_by.find("lubrication rate (wall)"), std::string::npos);
  // The implicit integrator is limited by the contacts only: hydration here.
  EXPECT_DOUBLE_EQ(d.dt_stable_implicit, 0.1 * d.hydration_period);
  EXPECT_NEAR(d.dt_bound_implicit, d.hydration_period / kPi, 1e-12 * d.hydration_period);
  EXPECT_LE(d.dt_stable_explicit, d.dt_stable_implicit);
  // The paper's dt = 1e-10 s is unstable explicitly at the wall (§8).
  EXPECT_LT(d.dt_stable_explicit, 1e-10);

  // Without lubrication the hydration spring is the fastest.
  const DerivedScales nolub = derive_scales(load_scene("", {"lubrication.enabled=false"}));
  EXPECT_DOUBLE_EQ(nolub.dt_stable_explicit, 0.1 * nolub.hydration_period);
  // A soft hydration layer leaves the JKR pair contact as the fastest.
  const DerivedScales soft = derive_scales(load_scene("", {"lubrication.enabled=false", "walls.hydration_F0=2e5"}));
  EXPECT_DOUBLE_EQ(soft.dt_stable_explicit, 0.1 * soft.pair.period);
  EXPECT_NE(soft.explicit_limit_by.find("JKR period (pair)"), std::string::npos);
  // An adhesive wall adds its JKR contact: a stiffer wall makes it the fastest.
  const DerivedScales wall = derive_scales(load_scene(
      "", {"lubrication.enabled=false", "walls.hydration_F0=2e5", "walls.lower=adhesive", "walls.young_modulus=1e12",
           "walls.surface_energy=1e-2"}));
  EXPECT_DOUBLE_EQ(wall.dt_stable_explicit, 0.1 * wall.wall.period);
  EXPECT_LT(wall.wall.period, wall.pair.period);
}

TEST(SceneDocs, EveryKeyIsDocumentedAndTheQuickstartRuns) {
  const std::string docs = read_file(fs::path(COAGFLOW_SOURCE_DIR) / "docs" / "scenes.md");
  ASSERT_FALSE(docs.empty());
  for (const std::string& key : scene_keys()) {
    const std::string section = key.substr(0, key.find('.'));
    const std::string name = key.substr(key.find('.') + 1);
    const auto heading = docs.find("## [" + section + "]");
    ASSERT_NE(heading, std::string::npos) << section;
    const auto next = docs.find("\n## ", heading + 1);
    const auto row = docs.find("| `" + name + "` |", heading);
    EXPECT_TRUE(row != std::string::npos && row < next) << key << " is not in the [" << section << "] table";
  }
  // The quickstart (README command 1) shows the whole model, within about a
  // minute on 2 cores: the fluid coupled both ways, an adhesive wall, and
  // at most 1e5 steps of 1500 particles.
  const Scene quick = load_scene((fs::path(COAGFLOW_SOURCE_DIR) / "examples" / "quickstart.toml").string());
  const DerivedScales d = derive_scales(quick);
  EXPECT_GE(d.steps_estimate, 20000);
  EXPECT_LE(d.steps_estimate, 100000);
  EXPECT_LE(quick.scene.n_particles, 1500);
  EXPECT_EQ(quick.flow.coupling, "two-way");
  EXPECT_EQ(quick.walls.lower, "adhesive");
}
