// site_decider: argument parsing and exit codes only; the work is in the library.
#include <CLI/CLI.hpp>
#include <iostream>

#include "lunarsite/lunarsite.hpp"

int main(int argc, char** argv) {
  CLI::App app{"site_decider: choose a new lunar landing site when the original is out of reach"};
  std::string map_path;
  app.add_option("--map", map_path, "scenario file (obstacles.yaml)")->check(CLI::ExistingFile);
  app.set_version_flag("--version", std::string("site_decider ") + lunarsite::version());
  CLI11_PARSE(app, argc, argv);
  std::cout << "site_decider " << lunarsite::version() << "\n" << app.help();
  return 0;
}
