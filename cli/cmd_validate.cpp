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
    auto sets = std::make_shared<std::vector<std::string>>();
    cmd->add_option("graphs", *paths, "Graph files (JSON)")->required();
    cmd->add_option("--set", *sets, kSetFlagHelp)->allow_extra_args(false);
    cmd->add_flag("-q,--quiet", *quiet, "Print nothing for files without errors");
    return [paths, quiet, sets] {
        const auto overrides = parse_set_flags(*sets);
        if (!overrides) return kExitBadInput;
        int status = kExitOk;
        for (const auto& path : *paths) {
            const auto program = load_graph(path, !*quiet, *overrides);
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
