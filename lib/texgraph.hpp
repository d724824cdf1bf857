#pragma once
// texgraph as a library: the stable interface for programs that link texgraph::texgraph
// (docs/library.md). Installed as <texgraph/texgraph.hpp>; the headers it includes are
// installed under include/texgraph/ with the layout of lib/ and noise/.
//
// Common principles (each header says its exceptions):
// - Errors are values: compile_text() fills a Diagnostics list with the located messages
//   `texgraph validate` prints (Diagnostics::format()); writers return false with an error
//   that starts with the file's path and says why ("write failed: no space left on device").
//   Nothing here prints or exits.
// - A compiled Program is immutable and may be baked from any number of threads at once.
//   Bakes are bit-identical for any thread count, tile size and block size.
// - Pixels are linear float, interleaved, row 0 at the top; pixel (i, j) of a W x H bake is
//   evaluated at ((i + 0.5) / W, (j + 0.5) / H); voxels likewise at their centres.
// - Every file is written atomically (a temporary name, checked writes, fsync, rename).
//
// The stable parts: compile_text / parse_graph / compile with CompileOptions and
// ParameterOverride; builtin_nodes(); Program's outputs(), packs(), tileable();
// describe_graph(); bake_2d / bake_3d with BakeOptions / VolumeBakeOptions; Image, Volume;
// write_image and WriteTransaction; MipPyramid and write_mip_pyramid; VdbWriter. Other
// declarations in the included headers may change between minor versions.

#include "bake/bake.hpp"
#include "bake/bake_job.hpp"
#include "bake/material.hpp"
#include "bake/mip_job.hpp"
#include "graph/interface.hpp"
#include "graph/program.hpp"
#include "image/image_io.hpp"
#include "mip/mip_io.hpp"
#include "mip/mip_pyramid.hpp"
#include "nodes/nodes.hpp"
#include "volume/vdb.hpp"
