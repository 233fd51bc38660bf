// rayleigh_mode2: the mode-2 oscillation of a free drop with the physical surface tension
// (tools/rayleigh_mode2.h), for scripts/validate-physical-rayleigh.sh. Prints one line:
//   ratio particles crossings frequency rayleigh_frequency frequency/rayleigh
//   second_half_amplitude last_half_amplitude            (SI units; amplitudes of D in m^2)
#include <CLI/CLI.hpp>
#include <cstdio>

#include "tools/rayleigh_mode2.h"

int main(int argc, char** argv) {
  CLI::App app{"Mode-2 oscillation of a free drop, physical surface tension"};
  droplet::rayleigh::DropSpec spec;
  app.add_option("--ratio", spec.radius_over_spacing, "R / dx")->capture_default_str();
  app.add_option("--amplitude", spec.amplitude, "First excursion of the poles, in R")
      ->capture_default_str();
  app.add_option("--end", spec.end_time, "Simulated time, s")->capture_default_str();
  app.add_option("--gamma", spec.surface_tension, "Surface tension, N/m")->capture_default_str();
  app.add_option("--threads", spec.threads, "OpenMP threads")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  const droplet::rayleigh::Oscillation o = droplet::rayleigh::run(spec);
  std::printf("%g %zu %zu %.6g %.6g %.4f %.3g %.3g\n", spec.radius_over_spacing, o.particles,
              o.crossings, o.frequency, o.rayleigh_frequency, o.frequency / o.rayleigh_frequency,
              o.second_half_amplitude, o.last_half_amplitude);
  return 0;
}
