// geardyn CLI — the subcommands. Each takes the arguments after its name and returns an exit
// status (common.hpp). To add one: write cli/cmd_NAME.cpp, declare it here, list it in main.cpp.
#pragma once

#include <string>
#include <vector>

namespace geardyn::cli {

using Args = std::vector<std::string>;

int cmd_modes(const Args& args);
int cmd_simulate(const Args& args);
int cmd_compare(const Args& args);
int cmd_frf(const Args& args);
int cmd_sweep(const Args& args);
int cmd_merge(const Args& args);
int cmd_plot(const Args& args);
int cmd_periodic(const Args& args);
int cmd_frc(const Args& args);
int cmd_damping(const Args& args);
int cmd_fit(const Args& args);

}  // namespace geardyn::cli
