// texgraph validate GRAPH.json: report every problem in the file.

#include <iostream>
#include <memory>

#include "commands.hpp"
#include "common.hpp"

namespace texgraph::cli {

Run add_validate_command(CLI::App& app) {
    auto* cmd = app.add_subcommand("validate", "Check a graph file and report every problem in it");
    auto path = std::make_shared<std::string>();
    auto quiet = std::make_shared<bool>(false);
    cmd->add_option("graph", *path, "Graph file (JSON)")->required();
    cmd->add_flag("-q,--quiet", *quiet, "Print nothing on success");
    return [path, quiet] {
        const auto program = load_graph(*path);
        if (!program) return kExitBadInput;
        if (!*quiet)
            std::cout << *path << ": ok (" << program->nodes().size() << " nodes, " << program->outputs().size()
                      << " outputs" << (program->tileable() ? ", tileable" : "") << ")\n";
        return kExitOk;
    };
}

}  // namespace texgraph::cli
