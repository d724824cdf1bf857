// Loads texgraph-io.so (io_module.hpp) and serves its tables as image_io_backend() and
// vdb_backend(), in place of the definitions in lib/image/image_io.cpp and lib/volume/vdb.cpp,
// which are therefore not linked into the command.

#include "io_module.hpp"

#ifdef TEXGRAPH_IO_MODULE

#include <dlfcn.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>

#include "common.hpp"
#include "image/image_io_backend.hpp"
#include "image/output_file.hpp"
#include "volume/vdb_backend.hpp"

namespace texgraph {

namespace {

namespace fs = std::filesystem;

struct Module {
    const IoModuleTables* tables = nullptr;
    std::string error;  // when tables is null
};

/// The module's path: beside the binary (a build tree), else where the install puts it
/// (TEXGRAPH_IO_MODULE_INSTALLED, relative to the binary's folder).
std::string module_path() {
    std::error_code ec;
    const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    const fs::path folder = ec ? fs::path(".") : exe.parent_path();
    const fs::path beside = folder / "texgraph-io.so";
    if (fs::exists(beside, ec)) return beside.string();
    return (folder / TEXGRAPH_IO_MODULE_INSTALLED).lexically_normal().string();
}

Module load() {
    Module m;
    const std::string path = module_path();
    const auto fail = [&](const std::string& reason) {
        m.error = "cannot load image I/O module " + path + ": " + reason;
        return m;
    };
    // Lazy binding, as the dynamic loader does for the libraries a binary links.
    void* handle = dlopen(path.c_str(), RTLD_LAZY | RTLD_LOCAL);
    if (!handle) {
        // dlerror() names the file itself: "PATH: cannot open shared object file: ...".
        const char* text = dlerror();
        std::string why = text ? text : "unknown error";
        if (why.rfind(path + ": ", 0) == 0) why.erase(0, path.size() + 2);
        return fail(why);
    }
    using Entry = const IoModuleTables* (*)();
    const auto entry = reinterpret_cast<Entry>(dlsym(handle, "texgraph_io_module"));
    if (!entry) return fail("it has no entry point texgraph_io_module");
    const IoModuleTables* tables = entry();
    if (!tables || tables->abi != kIoModuleAbi || !tables->image || !tables->vdb)
        return fail("it was built from another version of texgraph");
    m.tables = tables;  // never unloaded: its code runs until the process exits
    return m;
}

const Module& module() {
    static const Module m = load();
    return m;
}

/// The loaded tables; a use that finds the module missing ends the process (io_module.hpp).
const IoModuleTables& tables() {
    const Module& m = module();
    if (m.tables) return *m.tables;
    remove_temporaries_now();
    std::fflush(stdout);
    cli::print_error(m.error);
    _exit(cli::kExitFailure);
}

}  // namespace

const ImageIoBackend& image_io_backend() { return *tables().image; }
const VdbBackend& vdb_backend() { return *tables().vdb; }

bool cli::load_io_module(std::string& error) {
    const Module& m = module();
    if (!m.tables) error = m.error;
    return m.tables != nullptr;
}

}  // namespace texgraph

#else

namespace texgraph::cli {

// OpenImageIO and OpenVDB are linked in: nothing to load.
bool load_io_module(std::string&) { return true; }

}  // namespace texgraph::cli

#endif
