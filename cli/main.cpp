// texgraph: procedural textures from node graphs.

#include <exception>
#include <iostream>

#include "commands.hpp"
#include "common.hpp"

int main(int argc, char** argv) {
    using namespace texgraph::cli;
    CLI::App app{"texgraph: procedural texture synthesis from node graphs", "texgraph"};
    app.set_version_flag("--version", std::string("texgraph 0.1.0"));
    app.require_subcommand(1);
    const Run bake = add_bake_command(app);
    const Run batch = add_batch_command(app);
    const Run validate = add_validate_command(app);
    const Run info = add_info_command(app);
    const Run nodes = add_nodes_command(app);
    const Run mip = add_mip_command(app);
    const Run assemble = add_assemble_command(app);
    const Run preview = add_preview_command(app);
    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForAllHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForVersion& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        app.exit(e);
        return kExitBadInput;
    }
    try {
        if (app.got_subcommand("bake")) return bake();
        if (app.got_subcommand("batch")) return batch();
        if (app.got_subcommand("validate")) return validate();
        if (app.got_subcommand("info")) return info();
        if (app.got_subcommand("nodes")) return nodes();
        if (app.got_subcommand("mip")) return mip();
        if (app.got_subcommand("assemble")) return assemble();
        if (app.got_subcommand("preview")) return preview();
    } catch (const std::bad_alloc&) {
        print_error("out of memory");
        return kExitFailure;
    } catch (const std::exception& e) {
        print_error(e.what());
        return kExitFailure;
    }
    return kExitBadInput;
}
