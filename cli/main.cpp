// texgraph: procedural textures from node graphs.

#include <signal.h>
#include <unistd.h>

#include <cstring>
#include <exception>
#include <iostream>

#include "commands.hpp"
#include "common.hpp"
#include "io_module.hpp"

namespace {

/// SIGINT, SIGTERM (a job system's cancel or preemption) and SIGHUP: remove every temporary
/// file of this process (existing outputs were never touched), say so, exit 128 + signal.
void on_signal(int sig) {
    texgraph::remove_temporaries_now();
    const char* name = sig == SIGINT ? "SIGINT" : sig == SIGTERM ? "SIGTERM" : "SIGHUP";
    const char* head = "texgraph: stopped by ";
    const char* tail = "; no file was written or changed by the unfinished step\n";
    [[maybe_unused]] ssize_t n = ::write(STDERR_FILENO, head, std::strlen(head));
    n = ::write(STDERR_FILENO, name, std::strlen(name));
    n = ::write(STDERR_FILENO, tail, std::strlen(tail));
    _exit(128 + sig);
}

void install_signal_handlers() {
    struct sigaction sa {};
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    for (int sig : {SIGINT, SIGTERM, SIGHUP}) sigaction(sig, &sa, nullptr);
    // Past a file-size limit (ulimit -f) a write then fails with EFBIG, reported as an error
    // naming the file, instead of the signal killing the process with its temporary files.
    signal(SIGXFSZ, SIG_IGN);
}

}  // namespace

int main(int argc, char** argv) {
    using namespace texgraph::cli;
    install_signal_handlers();
    CLI::App app{"texgraph: procedural texture synthesis from node graphs", "texgraph"};
    app.set_version_flag("--version", std::string("texgraph ") + TEXGRAPH_VERSION);
    app.require_subcommand(1);
    const Run bake = add_bake_command(app);
    const Run batch = add_batch_command(app);
    const Run validate = add_validate_command(app);
    const Run info = add_info_command(app);
    const Run nodes = add_nodes_command(app);
    const Run mip = add_mip_command(app);
    const Run assemble = add_assemble_command(app);
    const Run preview = add_preview_command(app);
    const Run report = add_report_command(app);
    const Run watch = add_watch_command(app);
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
    // The commands that read or write images load that code now, to fail before any work if
    // it is missing; the others load it only for a graph's image or volume node (io_module.hpp).
    for (const char* name : {"bake", "batch", "mip", "assemble", "preview", "watch"})
        if (std::string error; app.got_subcommand(name) && !load_io_module(error)) {
            print_error(error);
            return kExitFailure;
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
        if (app.got_subcommand("report")) return report();
        if (app.got_subcommand("watch")) return watch();
    } catch (const std::bad_alloc&) {
        print_error("out of memory");
        return kExitFailure;
    } catch (const std::exception& e) {
        print_error(e.what());
        return kExitFailure;
    }
    return kExitBadInput;
}
