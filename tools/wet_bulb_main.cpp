// wet_bulb: the wet-bulb temperature of water in air by four forms of the psychrometric
// relation (tools/wet_bulb.h), for scripts/validate-wet-bulb.sh. Prints one line:
//   air_temperature relative_humidity still_air adiabatic_saturation ventilated_psychrometer stull
// (degC, H in 0..1).
#include <CLI/CLI.hpp>
#include <cstdio>

#include "tools/wet_bulb.h"

int main(int argc, char** argv) {
  CLI::App app{"Wet-bulb temperature: still air, adiabatic saturation, psychrometer, Stull 2011"};
  double air = 35.0, humidity = 0.5;
  app.add_option("--air", air, "Air temperature, degC")->capture_default_str();
  app.add_option("--humidity", humidity, "Relative humidity, 0..1")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  namespace wb = droplet::wet_bulb;
  std::printf("%g %g %.4f %.4f %.4f %.4f\n", air, humidity, wb::still_air(air, humidity),
              wb::adiabatic_saturation(air, humidity), wb::ventilated_psychrometer(air, humidity),
              wb::stull(air, humidity));
  return 0;
}
