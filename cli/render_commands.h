// The command-line side of the pictures (cli/render.h): `droplet render OUTDIR`,
// `droplet plot OUTDIR`, and the --images options of `droplet run`. Kept out of main.cpp so that
// the CLI11 wiring of the pictures lives in one place.
#pragma once

#include <CLI/CLI.hpp>
#include <optional>
#include <string>

#include "cli/render.h"

namespace droplet {

class RenderCommands {
 public:
  // Adds the `render` and `plot` subcommands to `app` and --images (with --color-by, --size) to
  // the `run` subcommand.
  RenderCommands(CLI::App& app, CLI::App& run);

  // After parsing: the exit code of `render` or `plot` if one of them was given (0 done, 1 bad
  // input), else nothing.
  std::optional<int> dispatch();

  // What `droplet run --images` asks for; nothing without --images. Throws RenderError for a
  // bad --size or --color-by.
  std::optional<ImageOptions> run_images() const;

 private:
  CLI::App* render_ = nullptr;
  CLI::App* plot_ = nullptr;
  std::string dir_;
  bool images_ = false, surfaces_ = false, povray_ = false, movie_ = false, plots_ = false;
  std::string color_by_ = "temperature", size_ = "1280x720", eye_, look_at_, range_;
  double fov_deg_ = 30.0;
  double frame_rate_ = 0.0;  // 0: not given
  std::string plot_dir_, plot_size_ = "1280x720";
  bool run_images_ = false;
  std::string run_color_by_ = "temperature", run_size_ = "1280x720";
};

}  // namespace droplet
