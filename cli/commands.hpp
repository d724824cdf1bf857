#pragma once
// One file per subcommand: each adds itself to the app and returns its run function.

#include <CLI/CLI.hpp>
#include <functional>

namespace texgraph::cli {

using Run = std::function<int()>;

Run add_bake_command(CLI::App& app);
Run add_batch_command(CLI::App& app);
Run add_validate_command(CLI::App& app);
Run add_info_command(CLI::App& app);
Run add_nodes_command(CLI::App& app);
Run add_mip_command(CLI::App& app);
Run add_assemble_command(CLI::App& app);
Run add_preview_command(CLI::App& app);
Run add_report_command(CLI::App& app);
Run add_watch_command(CLI::App& app);

}  // namespace texgraph::cli
