#include <memory>
#include <string>

#include "commands.hpp"
#include "pbdwood/io/prep.hpp"

namespace pbdwood::app {

void add_prep_command(CLI::App& app, Action& action) {
  CLI::App* prep = app.add_subcommand(
      "prep",
      "Build a scene's particles, rods and groups as run does; write them for ParaView with "
      "summary.json");
  struct Arguments {
    PrepOptions options;
    bool quiet = false;
  };
  const auto args = std::make_shared<Arguments>();
  prep->add_option("scene", args->options.scene, "Scene file (JSON, wood/SCENE_SCHEMA.md)")
      ->required()
      ->type_name("FILE");
  prep->add_option("--out", args->options.out,
                   "Output directory; replaced whole on success, left untouched on failure")
      ->required()
      ->type_name("DIR");
  prep->add_flag("--quiet", args->quiet, "No progress line on stderr");
  prep->callback([args, &action] {
    action = [args] {
      args->options.progress = !args->quiet;
      return prep_scene(args->options);
    };
  });
}

}  // namespace pbdwood::app
