// young_laplace: the axisymmetric sessile drop of Young-Laplace for a volume and contact angle
// (tools/young_laplace.h), for scripts. Prints one line:
//   base_radius height apex_radius volume capillary_length bond      (SI units)
// --names prints the names first; --profile prints the profile (x z per line) after it.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>
#include <stdexcept>

#include "tools/young_laplace.h"

int main(int argc, char** argv) {
  CLI::App app{"Axisymmetric sessile drop of Young-Laplace (tools/young_laplace.h)"};
  droplet::young_laplace::DropSpec spec;
  bool names = false, profile = false;
  int steps = 4000;
  app.add_option("--volume", spec.volume, "Drop volume, m^3")->required();
  app.add_option("--angle", spec.contact_angle_deg, "Contact angle, degrees (0-180)")->required();
  app.add_option("--gamma", spec.surface_tension, "Surface tension, N/m")->capture_default_str();
  app.add_option("--rho", spec.density, "Liquid density, kg/m^3")->capture_default_str();
  app.add_option("--g", spec.gravity, "Gravity normal to the plate, m/s^2")->capture_default_str();
  app.add_option("--steps", steps, "Runge-Kutta steps in the tangent angle")->capture_default_str();
  app.add_flag("--names", names, "Print the column names first");
  app.add_flag("--profile", profile, "Print the profile (x z, m, depth below the apex) after");
  CLI11_PARSE(app, argc, argv);
  try {
    const droplet::young_laplace::Drop d = droplet::young_laplace::solve(spec, steps);
    if (names) std::printf("base_radius height apex_radius volume capillary_length bond\n");
    std::printf("%.10g %.10g %.10g %.10g %.10g %.10g\n", d.base_radius, d.height, d.apex_radius,
                d.volume, d.capillary_length, d.bond);
    if (profile)
      for (const auto& p : d.profile) std::printf("%.10g %.10g\n", p.x, p.z);
  } catch (const std::invalid_argument& e) {
    std::cerr << "young_laplace: " << e.what() << "\n";
    return 1;  // bad input, as droplet exits
  }
  return 0;
}
