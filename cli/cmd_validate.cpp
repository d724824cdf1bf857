// texgraph validate GRAPH.json...: report every problem in each file.

#include <iostream>
#include <memory>

#include "commands.hpp"
#include "common.hpp"

namespace texgraph::cli {

Run add_validate_command(CLI::App& app) {
    auto* cmd = app.add_subcommand("validate", "Check graph files and report every problem in them");
    auto paths = std::make_shared<std::vector<std::string>>();
    auto quiet = std::make_shared<bool>(false);
    cmd->add_option("graphs", *paths, "Graph files (JSON)")->required();
    cmd->add_flag("-q,--quiet", *quiet, "Print nothing for files without errors");
    return [paths, quiet] {
        int status = kExitOk;
        for (const auto& path : *paths) {
            const auto program = load_graph(path, !*quiet);
            if (!program) {
                status = kExitBadInput;
                continue;
            }
            if (!*quiet)
                std::cout << path << ": ok (" << program->nodes().size() << " nodes, "
                          << program->outputs().size() << " outputs"
                          << (program->tileable() ? ", tileable" : "") << ")\n";
        }
        return status;
    };
}

}  // namespace texgraph::cli
