// The `arbor` command line: one subcommand per file in this folder.
#include <exception>
#include <iostream>
#include <map>
#include <string>

#include "arbor/io/error.hpp"
#include "commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{
      "ArborSLAM: LiDAR SLAM for orchards and vineyards (LeGO-LOAM front end, Scan Context loop "
      "detection, NDT-ICP loop verification, pose-graph back end)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "arbor 0.1.0");

  std::map<const CLI::App*, arbor::cli::Runner> runners;
  const auto add = [&](const arbor::cli::Runner& run) { runners[app.get_subcommands({}).back()] = run; };
  add(arbor::cli::register_eval(app));
  add(arbor::cli::register_info(app));
  add(arbor::cli::register_simulate(app));
  add(arbor::cli::register_run(app));
  add(arbor::cli::register_loops(app));
  add(arbor::cli::register_compare(app));
  add(arbor::cli::register_report(app));
  add(arbor::cli::register_sensor(app));
  add(arbor::cli::register_localize(app));

  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {  // --help, --version
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // One line, and the exit code of every other bad input.
    std::cerr << "arbor: error: " << e.what() << " (see --help)\n";
    return 2;
  }
  try {
    for (const CLI::App* sub : app.get_subcommands()) return runners.at(sub)();
  } catch (const arbor::io::IoError& e) {
    std::cerr << "arbor: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "arbor: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
