// traverse-vehicle: the vehicle image's command line (docs/vehicle.md). The work is in
// vehicle_image.cpp; this file parses the options.
#include <CLI/CLI.hpp>

#include <cstdio>

#include "firmware_like/boards/vehicle/vehicle_image.hpp"
#include "traverse_version.hpp"

int main(int argc, char** argv) {
  traverse::boards::VehicleOptions options;
  CLI::App app{
      "traverse-vehicle: the Traverse controller in real time on the vehicle (docs/vehicle.md).\n"
      "Opens the devices the vehicle file names, starts idle with the wheels held at zero and\n"
      "drives to the goal after a start command. SIGINT/SIGTERM stop the vehicle, save the map\n"
      "memory and the learnt models and exit 0; a second signal exits at once."};
  app.add_option("--vehicle", options.vehicle_file,
                 "the vehicle file: devices, rate groups, state folder (config/vehicle/NAME.toml)")
      ->required();
  app.add_option("--goal", options.goal_file, "the mission's goal file (docs/supervisor.md)")
      ->required();
  app.add_option("--state", options.state_dir,
                 "the folder for what it learns (default: the vehicle file's state_dir)");
  app.add_option("--seconds", options.seconds, "stop after S seconds (default: run until a signal)")
      ->check(CLI::NonNegativeNumber);
  app.add_flag("--start", options.start,
               "start the mission at once (bench tests; on the robot the operator starts it)");
  app.add_flag("--until-done", options.until_done, "stop once the mission has ended");
  app.add_option("--summary", options.summary, "write the run's figures to FILE as JSON at exit");
  app.add_option("--board", options.board,
                 "run one board of the vehicle file's split ([[board]] NAME: its nodes and "
                 "devices only; default: every node in this process)");
  app.set_version_flag("--version", std::string("traverse-vehicle ") + TRAVERSE_VERSION +
                                        " (commit " + TRAVERSE_GIT_COMMIT + ")");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  return traverse::boards::run_vehicle(options, stdout, stderr);
}
