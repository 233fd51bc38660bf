// stokes_first: Stokes' first problem in the simulation against its closed form
// (tools/stokes_first.h), for scripts/validate-wall-viscosity.sh. Prints one line:
//   dx particles time loss_centre loss_slab loss_reference centre/reference slab/reference
//   profile_rms profile_max lowest_layer effective_slip estimate/reference
//                                                          (SI units; profile errors in U)
// and with --profile the centre's layers after it: height velocity reference.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <map>
#include <string>

#include "tools/stokes_first.h"

int main(int argc, char** argv) {
  CLI::App app{"Stokes' first problem: a slab set moving over a plate, against the closed form"};
  droplet::stokes::SlabSpec spec;
  std::string slip = "no_slip";
  std::string density = "continuum";
  bool profile = false;
  app.add_option("--dx", spec.spacing, "Particle spacing, m")->capture_default_str();
  app.add_option("--speed", spec.speed, "Initial speed U, m/s")->capture_default_str();
  app.add_option("--nu", spec.kinematic_viscosity, "Kinematic viscosity, m^2/s")
      ->capture_default_str();
  app.add_option("--end", spec.end_time, "Simulated time, s")->capture_default_str();
  app.add_option("--slip", slip, "Wall slip: no_slip, navier or free")->capture_default_str();
  app.add_option("--slip-length", spec.slip_length, "Navier slip length b, m")
      ->capture_default_str();
  app.add_option("--wall-density", density, "fluid.wall_density: continuum or layered")
      ->check(CLI::IsMember({"continuum", "layered"}))
      ->capture_default_str();
  app.add_option("--alpha", spec.viscosity_alpha, "Monaghan's artificial viscosity alpha")
      ->capture_default_str();
  app.add_option("--sound-speed", spec.sound_speed, "c0, m/s")->capture_default_str();
  app.add_option("--threads", spec.threads, "OpenMP threads")->capture_default_str();
  app.add_flag("--profile", profile, "Also print the centre's layers");
  CLI11_PARSE(app, argc, argv);
  const std::map<std::string, droplet::WallSlip> slips{{"free", droplet::WallSlip::free},
                                                       {"no_slip", droplet::WallSlip::no_slip},
                                                       {"navier", droplet::WallSlip::navier}};
  if (!slips.contains(slip)) {
    std::fprintf(stderr, "--slip: expected free, no_slip or navier, got \"%s\"\n", slip.c_str());
    return 2;
  }
  spec.slip = slips.at(slip);
  spec.wall_density =
      density == "layered" ? droplet::WallDensity::layered : droplet::WallDensity::continuum;
  const droplet::stokes::SlabResult r = droplet::stokes::run(spec);
  std::printf("%g %zu %.6g %.6g %.6g %.6g %.4f %.4f %.4f %.4f %.4g %.4g %.4f\n", spec.spacing,
              r.particles, r.time, r.momentum_loss_centre, r.momentum_loss_slab, r.reference_loss,
              r.momentum_loss_centre / r.reference_loss, r.momentum_loss_slab / r.reference_loss,
              r.profile_rms, r.profile_max, r.lowest_layer, r.effective_slip,
              r.estimate_loss / r.reference_loss);
  if (profile) {
    for (const droplet::stokes::Layer& l : r.layers)
      std::printf("  %.6g %.6g %.6g\n", l.height, l.velocity, l.reference);
  }
  return 0;
}
