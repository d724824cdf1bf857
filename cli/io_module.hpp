#pragma once
// The texgraph command's image and volume I/O, loaded on first use.
//
// OpenImageIO and OpenVDB bring ~250 shared libraries with them, and loading those was most
// of every command's start-up (docs/performance.md, "Start-up"). The command therefore links
// neither: their code (the objects of lib/image/image_io.cpp and lib/volume/vdb.cpp) goes into
// a module, texgraph-io.so, which the command loads the first time it reads or writes an image
// or a volume. `texgraph --help`, `nodes`, `validate` and `info` of graphs without image or
// volume nodes never load it. The module is found beside the binary (the build tree:
// build/texgraph and build/texgraph-io.so), else installed in lib/texgraph/ beside bin/. It
// uses the command's one copy of the rest of texgraph (the temporary-file registry, the
// allocation guard's operator new), which the command exports to it (host_exports.list).
//
// Programs that link texgraph's libraries (tests, samples/embed) and the sanitizer builds
// have OpenImageIO and OpenVDB linked in and load nothing.

#include <string>

namespace texgraph {

struct ImageIoBackend;
struct VdbBackend;

/// What the module's entry point, texgraph_io_module(), returns.
struct IoModuleTables {
    int abi;  // kIoModuleAbi of the module's build
    const ImageIoBackend* image;
    const VdbBackend* vdb;
};
/// Changes whenever IoModuleTables, ImageIoBackend or VdbBackend change.
inline constexpr int kIoModuleAbi = 3;

namespace cli {

/// Loads the module now, unless it is loaded or linked in. False with error ("cannot load
/// image I/O module PATH: reason") when it cannot be loaded. Thread-safe. Later uses that
/// find it missing print that error and exit with status 1 (after removing this process's
/// temporary files); commands that write images call this first so that they fail before
/// any work instead.
bool load_io_module(std::string& error);

}  // namespace cli
}  // namespace texgraph
