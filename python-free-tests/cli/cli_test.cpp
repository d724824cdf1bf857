// End to end through the real `texgraph` binary: every sample bakes, every bad input gets
// its message and exit code, no partial file is left behind, bakes do not depend on the
// thread count or tile size.

#include <fcntl.h>
#include <grp.h>
#include <gtest/gtest.h>
#include <linux/capability.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "cli_util.hpp"
#include "graph/program.hpp"
#include "image/image_io.hpp"
#include "nodes/nodes.hpp"
#include "test_util.hpp"

namespace texgraph {
namespace {

namespace fs = std::filesystem;
using test::contains;
using test::identical;
using test::quote;
using test::read_file;
using test::read_ok;
using test::write_file;

const fs::path kSourceDir = test::source_dir();
const fs::path kBadDir = kSourceDir / "python-free-tests" / "data" / "bad";

/// Exit codes of the command line (cli/common.hpp).
constexpr int kExitOk = 0;
constexpr int kExitBadInput = 2;

struct CliResult {
    int status = -1;
    std::string out;  // stdout
    std::string err;  // stderr
};

/// Runs `PREFIX texgraph ARGS` (ARGS already quoted), capturing stdout and stderr apart.
CliResult texgraph_with_prefix(const std::string& prefix, const std::string& args) {
    static std::atomic<int> counter{0};
    const fs::path out_file =
        fs::temp_directory_path() /
        ("texgraph-cli-stdout-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
    CliResult r;
    // run_command adds 2>&1 after the parentheses: stderr is captured, stdout goes to the file.
    r.status = test::run_command(
        "(" + prefix + quote(test::texgraph_binary()) + " " + args + " > " + quote(out_file.string()) + ")",
        &r.err);
    r.out = read_file(out_file);
    fs::remove(out_file);
    return r;
}

/// Runs `texgraph ARGS` (ARGS already quoted), capturing stdout and stderr apart.
CliResult texgraph(const std::string& args) { return texgraph_with_prefix("", args); }

/// texgraph(ARGS) killed after `seconds` (exit status 124 then).
CliResult texgraph_timed(int seconds, const std::string& args) {
    return texgraph_with_prefix("timeout " + std::to_string(seconds) + " ", args);
}

/// Every entry of a directory, hidden ones included, sorted.
std::vector<std::string> list_dir(const fs::path& dir) {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
    std::sort(names.begin(), names.end());
    return names;
}

/// Two outputs: a colour (srgb) and a float (linear). Uses coordinate-moving nodes
/// (fractal octaves, transform) so that tile edges and thread splits would show.
const char* const kMaterialGraph = R"({
  "texgraph": 1,
  "nodes": {
    "base":   {"type": "perlin", "frequency": 5, "seed": 3},
    "fbm":    {"type": "fbm", "input": "base", "octaves": 5},
    "moved":  {"type": "transform", "input": "fbm", "translate": [0.25, 0.125, 0], "scale": 0.5},
    "height": {"type": "remap", "input": "moved", "from_min": -1, "from_max": 1, "to_min": 0, "to_max": 1},
    "albedo": {"type": "ramp", "input": "height",
               "stops": [[0.0, [0.1, 0.2, 0.3]], [0.6, [0.8, 0.5, 0.2]], [1.0, [1, 1, 1]]]}
  },
  "outputs": {"albedo": {"node": "albedo", "color_space": "srgb"}, "height": "height"}
})";

/// Writes kMaterialGraph into dir and returns its path.
std::string material_graph(const fs::path& dir) {
    const fs::path p = dir / "material.json";
    write_file(p, kMaterialGraph);
    return p.string();
}

// --- The bad-input corpus -----------------------------------------------------------------

struct BadInput {
    std::string file;  // in python-free-tests/data/bad/
    int exit_code;
    std::string message;  // a substring of stderr, from the file name on: "name.json:L:C: error: ..."
};

// One entry per file of the corpus; CorpusHasAnEntryForEveryFile keeps the two in step.
const std::vector<BadInput>& bad_inputs() {
    static const std::vector<BadInput> table = {
        {"empty.json", 2, "empty.json:1:1: error: expected a value, got the end of the file"},
        {"whitespace_only.json", 2,
         "whitespace_only.json:4:1: error: expected a value, got the end of the file"},
        {"binary.json", 2, "binary.json:1:1: error: expected a value, got byte 0x89"},
        {"not_an_object.json", 2,
         "not_an_object.json:1:1: error: a graph file must be a JSON object, got an array"},
        {"truncated.json", 2, "truncated.json:5:45: error: unterminated string"},
        {"truncated_object.json", 2,
         "truncated_object.json:4:1: error: expected a string key, got the end of the file"},
        {"missing_comma.json", 2,
         "missing_comma.json:4:31: error: expected ',' or '}' after an object member, got '\"'"},
        {"trailing_comma.json", 2, "trailing_comma.json:5:3: error: expected a string key, got '}'"},
        {"trailing_garbage.json", 2,
         "trailing_garbage.json:8:1: error: unexpected text after the JSON document"},
        {"duplicate_node.json", 2, "duplicate_node.json:5:5: error: duplicate key \"base\""},
        {"deep_nesting.json", 2, "deep_nesting.json:4:106: error: nesting deeper than 64 levels"},
        {"huge_number.json", 2, "huge_number.json:4:45: error: number out of range: 1e999"},
        {"invalid_number.json", 2,
         "invalid_number.json:4:45: error: invalid number: leading zeros are not allowed"},
        {"huge_constant.json", 2,
         "huge_constant.json:4:49: error: node 'base' (constant): field 'value' must be within the float "
         "range "
         "(magnitude at most 3.4e+38), got 1e+300"},
        {"control_character.json", 2,
         "control_character.json:4:26: error: control character inside a string"},
        {"bad_escape.json", 2, "bad_escape.json:4:29: error: invalid escape '\\q'"},
        {"wrong_version.json", 2,
         "wrong_version.json:2:15: error: unsupported file format version 2 (expected 1)"},
        {"missing_version.json", 2,
         "missing_version.json:1:1: error: missing \"texgraph\": 1 (the file format version)"},
        {"unknown_top_level_key.json", 2,
         "unknown_top_level_key.json:6:3: error: unknown top-level key \"output\" (did you mean 'outputs'?)"},
        {"nodes_not_object.json", 2,
         "nodes_not_object.json:3:12: error: \"nodes\" must be an object of node id -> node, got an array"},
        {"node_not_object.json", 2,
         "node_not_object.json:4:13: error: node 'base': must be an object with a \"type\", got \"perlin\""},
        {"missing_type.json", 2, "missing_type.json:4:13: error: node 'base': has no \"type\""},
        {"unknown_node_type.json", 2,
         "unknown_node_type.json:4:22: error: node 'base': unknown node type 'perlim' (did you mean "
         "'perlin'?)"},
        {"unknown_field.json", 2,
         "unknown_field.json:5:53: error: node 'turb' (turbulence): field 'octave' is not a field of "
         "'turbulence' "
         "(did you mean 'octaves'?)"},
        {"string_for_number.json", 2,
         "string_for_number.json:5:64: error: node 'turb' (turbulence): field 'octaves' must be an integer "
         "in [1, 16], got \"six\" (an integer field takes no node id; to set it from outside the file, "
         "declare "
         "a graph parameter and write \"$name\")"},
        {"colour_for_float_input.json", 2,
         "colour_for_float_input.json:4:39: error: node 'base' (mix): field 'factor' expects a float (a "
         "number or "
         "a node id), got a colour [r, g, b]"},
        {"number_for_enum.json", 2,
         "number_for_enum.json:4:42: error: node 'base' (position): field 'axis' must be one of \"xyz\", "
         "\"x\", "
         "\"y\", \"z\", got 2"},
        {"non_integer.json", 2,
         "non_integer.json:4:40: error: node 'base' (perlin): field 'seed' must be an integer in [0, "
         "2147483647], "
         "got 1.5"},
        {"out_of_range.json", 2,
         "out_of_range.json:5:64: error: node 'turb' (turbulence): field 'octaves' must be an integer in [1, "
         "16], "
         "got 40"},
        {"bad_vector.json", 2,
         "bad_vector.json:4:49: error: node 'base' (perlin): field 'frequency' component y must be a number "
         "in "
         "[-4096, 4096], got \"eight\""},
        {"bad_ramp_stops.json", 2,
         "bad_ramp_stops.json:5:65: error: node 'map' (ramp): field 'stops' stop 2 of 2 has its position "
         "outside [0, 1]: got 2"},
        {"dangling_connection.json", 2,
         "dangling_connection.json:5:45: error: node 'turb' (turbulence): field 'input' refers to unknown "
         "node "
         "'bsae' (did you mean 'base'?)"},
        {"cycle.json", 2, "cycle.json:5:35: error: node 'b' (abs): field 'input' makes a cycle: a -> b -> a"},
        {"self_loop.json", 2,
         "self_loop.json:4:36: error: node 'a' (multiply): field 'a' makes a cycle: a -> a"},
        {"type_mismatch.json", 2,
         "type_mismatch.json:5:38: error: node 'map' (ramp): field 'input' expects a float, but node 'tint' "
         "(constant) gives a color; convert it with a 'luminance' node"},
        {"missing_required_input.json", 2,
         "missing_required_input.json:4:13: error: node 'base' (turbulence): field 'input' is required "
         "(connect a "
         "node or give a constant)"},
        {"missing_outputs.json", 2,
         "missing_outputs.json:1:1: error: missing \"outputs\" (which nodes to bake)"},
        {"empty_outputs.json", 2,
         "empty_outputs.json:6:14: error: \"outputs\" must be a non-empty object of output name -> node, got "
         "an "
         "empty object"},
        {"unknown_output_node.json", 2,
         "unknown_output_node.json:6:25: error: output 'height' refers to unknown node 'bas' (did you mean "
         "'base'?)"},
        {"bad_color_space.json", 2,
         "bad_color_space.json:6:57: error: output 'height': \"color_space\" must be \"srgb\" or \"linear\", "
         "got "
         "\"sRGB\""},
        // Material outputs and packed images (docs/materials.md).
        {"bad_output_bit_depth.json", 2,
         "bad_output_bit_depth.json:6:55: error: output 'height': \"bit_depth\" must be 8, 16, \"half\" or "
         "\"float\", got 24"},
        {"bad_pack_unknown_output.json", 2,
         "bad_pack_unknown_output.json:7:36: error: pack 'orm': channel 'g': unknown output 'rougness' (did "
         "you mean 'roughness'?)"},
        {"bad_pack_colour_channel.json", 2,
         "bad_pack_colour_channel.json:8:26: error: pack 'mask': channel 'r': output 'albedo' is a colour; "
         "one "
         "channel holds a float: name one of its channels ('albedo.r') or convert it with a 'luminance' "
         "node"},
        {"bad_pack_channel_key.json", 2,
         "bad_pack_channel_key.json:7:27: error: pack 'ms': unknown channel \"alpha\" (use \"r\", \"g\", "
         "\"b\" "
         "or \"a\")"},
        {"bad_pack_constant.json", 2,
         "bad_pack_constant.json:7:25: error: pack 'orm': channel 'r': a constant must be a number in [0, "
         "1], "
         "got 1.5"},
        {"bad_pack_not_object.json", 2,
         "bad_pack_not_object.json:7:11: error: \"pack\" maps image names to channel maps: put the channels "
         "under the packed image's name, e.g. \"pack\": {\"orm\": {\"r\": \"ao\", \"g\": \"roughness\", "
         "\"b\": \"metallic\"}}"},
        {"invalid_node_id.json", 2,
         "invalid_node_id.json:4:5: error: invalid node id \"base/1\": use letters, digits, '_', '-' and "
         "'.'"},
        {"clamp_min_above_max.json", 2,
         "clamp_min_above_max.json:5:64: error: node 'lim' (clamp): field 'max' must be at least 'min'"},
        {"zero_scale.json", 2,
         "zero_scale.json:5:60: error: node 'big' (transform): field 'scale' must not have a component "
         "within 1e-6 of zero"},
        {"tileable_frequency.json", 2,
         "tileable_frequency.json:4:45: error: node 'base' (perlin): field 'frequency' must be in [-256, "
         "256] in a "
         "tileable graph (the lattice repeats every 256 cells), got 300"},
        // Image files (in data/images/, beside this folder).
        {"image_missing.json", 2,
         "image_missing.json:4:40: error: node 'photo' (image): field 'path' cannot load "
         "../images/missing.png: "
         "no such file"},
        {"image_directory.json", 2,
         "image_directory.json:4:40: error: node 'photo' (image): field 'path' cannot load ../images: is a "
         "folder, not an image file"},
        {"image_corrupt.json", 2,
         "image_corrupt.json:4:40: error: node 'photo' (image): field 'path' cannot load "
         "../images/corrupt.png: "
         "not a readable image file"},
        {"image_truncated.json", 2,
         "image_truncated.json:4:40: error: node 'photo' (image): field 'path' cannot load "
         "../images/truncated.png: cannot read image: Read error: hit end of file"},
        {"image_oversize.json", 2,
         "image_oversize.json:4:40: error: node 'photo' (image): field 'path' cannot load "
         "../images/oversize.png: "
         "the image is 30000x30000 with 4 channels, more than the 256 MiB (as floats) an image node may "
         "load"},
        {"image_no_alpha.json", 2,
         "image_no_alpha.json:4:72: error: node 'mask' (image): field 'channel' is 'a' but rgb8.png has no "
         "alpha "
         "channel (it has 3 channels)"},
        // Parameters and sub-graphs (the files these use are in subgraphs/).
        {"unknown_parameter.json", 2,
         "unknown_parameter.json:6:61: error: node 'level' (mix): field 'factor' refers to unknown parameter "
         "'rougness' (did you mean 'roughness'?)"},
        {"parameter_out_of_range.json", 2,
         "parameter_out_of_range.json:6:64: error: node 'turb' (turbulence): field 'octaves' must be an "
         "integer in "
         "[1, 16], got 24 (parameter 'detail' is 24, its default)"},
        {"bad_parameter_declaration.json", 2,
         "bad_parameter_declaration.json:4:43: error: parameter 'scale': \"default\" must be a number in [0, "
         "4], "
         "got 9"},
        {"missing_subgraph.json", 2,
         "missing_subgraph.json:4:39: error: node 'rock' (graph): field 'path' cannot load sub-graph "},
        {"subgraph_cycle.json", 2,
         "subgraphs/cycle_back.json:5:39: error: node 'back' (graph): field 'path' makes a cycle of "
         "sub-graphs: "},
        {"subgraph_too_deep.json", 2,
         "subgraphs/deep8.json:5:39: error: node 'next' (graph): field 'path' nests sub-graphs more than 8 "
         "deep: "},
        {"subgraph_input_colour.json", 2,
         "subgraph_input_colour.json:6:72: error: node 'rock' (graph): field 'mask' expects a float, but "
         "node "
         "'tint' (constant) gives a color"},
        {"subgraph_input_cycle.json", 2,
         "subgraph_input_cycle.json:6:38: error: node 'loop' (abs): field 'input' makes a cycle: rock/scaled "
         "-> "
         "rock/mask -> loop -> rock/scaled"},
    };
    return table;
}

TEST(CliCorpus, CorpusHasAnEntryForEveryFile) {
    ASSERT_TRUE(fs::is_directory(kBadDir)) << kBadDir;
    std::set<std::string> in_table;
    for (const auto& b : bad_inputs())
        EXPECT_TRUE(in_table.insert(b.file).second) << "listed twice: " << b.file;
    std::set<std::string> on_disk;
    for (const auto& e : fs::directory_iterator(kBadDir)) {
        if (e.is_directory()) continue;  // files that corpus files use (sub-graphs)
        const std::string name = e.path().filename().string();
        on_disk.insert(name);
        EXPECT_TRUE(in_table.count(name))
            << name << " is in " << kBadDir
            << " but has no entry in bad_inputs() (expected exit code and message)";
    }
    for (const auto& name : in_table) EXPECT_TRUE(on_disk.count(name)) << name << " is listed but missing";
    EXPECT_GE(on_disk.size(), 40u);
}

TEST(CliCorpus, BakeRejectsEveryBadInputWithItsMessageAndWritesNothing) {
    const fs::path root = test::temp_dir();
    const fs::path out = root / "out";
    fs::create_directories(out);
    for (const auto& b : bad_inputs()) {
        SCOPED_TRACE(b.file);
        const fs::path graph = kBadDir / b.file;
        const auto r = texgraph("bake " + quote(graph.string()) + " --size 16 -o " +
                                quote((out / "sub" / "{output}.png").string()));
        EXPECT_EQ(r.status, b.exit_code) << r.err;
        EXPECT_TRUE(contains(r.err, b.message)) << "stderr:\n" << r.err;
        // The path is printed as given, so editors can jump to it.
        EXPECT_TRUE(contains(r.err, graph.string() + ":")) << r.err;
        EXPECT_EQ(r.out, "");
        EXPECT_EQ(list_dir(out), std::vector<std::string>{}) << "a failed bake left files behind";
    }
}

TEST(CliCorpus, ValidateRejectsEveryBadInputWithItsMessage) {
    // One process for the whole corpus (each start costs ~0.6 s here): validate takes many
    // files, reports each one's problems, and exits 2 if any file has an error. The exit
    // code per file is checked by the bake test above.
    std::string files;
    for (const auto& b : bad_inputs()) files += " " + quote((kBadDir / b.file).string());
    const auto r = texgraph("validate" + files);
    EXPECT_EQ(r.status, kExitBadInput);
    for (const auto& b : bad_inputs())
        EXPECT_TRUE(contains(r.err, b.message)) << b.file << ": stderr:\n" << r.err;
    EXPECT_EQ(r.out, "");
}

// --- Unreadable files (permission denied) --------------------------------------------------
// Root reads any file whatever its mode bits (CAP_DAC_OVERRIDE), and CI runs as root. So the
// child that runs texgraph first gives up the capabilities that bypass file permissions
// (from its bounding, permitted, effective and inheritable sets, so the binary it execs
// never has them either); where that is refused it drops to uid and gid 65534 instead. A
// process that is not root runs texgraph as it is.

constexpr int kCannotDropPrivileges = 125;

/// Gives up CAP_DAC_OVERRIDE, CAP_DAC_READ_SEARCH and CAP_FOWNER for good. Only system calls:
/// it runs in a child between fork and exec.
bool drop_permission_bypass() {
    const int caps[] = {CAP_DAC_OVERRIDE, CAP_DAC_READ_SEARCH, CAP_FOWNER};
    for (int c : caps)
        if (::prctl(PR_CAPBSET_DROP, c, 0, 0, 0) != 0) return false;
    __user_cap_header_struct header{_LINUX_CAPABILITY_VERSION_3, 0};
    __user_cap_data_struct data[_LINUX_CAPABILITY_U32S_3]{};
    if (::syscall(SYS_capget, &header, data) != 0) return false;
    for (int c : caps) {
        const unsigned bit = 1u << (c % 32);
        data[c / 32].effective &= ~bit;
        data[c / 32].permitted &= ~bit;
        data[c / 32].inheritable &= ~bit;
    }
    return ::syscall(SYS_capset, &header, data) == 0;
}

/// Runs `texgraph ARGS` as a process that file permissions apply to, stdout and stderr
/// captured apart (into files in `dir`).
CliResult texgraph_unprivileged(const std::vector<std::string>& args, const fs::path& dir) {
    std::vector<std::string> words = {test::texgraph_binary()};
    words.insert(words.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& w : words) argv.push_back(w.data());
    argv.push_back(nullptr);
    const fs::path out_path = dir / "stdout.txt", err_path = dir / "stderr.txt";
    const int out_fd = ::open(out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    const int err_fd = ::open(err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    CliResult r;
    if (out_fd < 0 || err_fd < 0) {
        ADD_FAILURE() << "cannot create " << out_path << " or " << err_path;
        return r;
    }
    const pid_t pid = ::fork();
    if (pid == 0) {
        ::dup2(out_fd, 1);
        ::dup2(err_fd, 2);
        if (::geteuid() == 0 && !drop_permission_bypass() &&
            (::setgroups(0, nullptr) != 0 || ::setgid(65534) != 0 || ::setuid(65534) != 0))
            ::_exit(kCannotDropPrivileges);
        ::execv(argv[0], argv.data());
        ::_exit(127);
    }
    ::close(out_fd);
    ::close(err_fd);
    int status = 0;
    if (pid < 0 || ::waitpid(pid, &status, 0) != pid) {
        ADD_FAILURE() << "cannot run " << words[0];
        return r;
    }
    r.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = read_file(out_path);
    r.err = read_file(err_path);
    fs::remove(out_path);
    fs::remove(err_path);
    EXPECT_NE(r.status, kCannotDropPrivileges) << "running as root, and could neither give up "
                                                  "CAP_DAC_OVERRIDE nor switch to uid 65534";
    return r;
}

// A FIFO or a folder given as `mip`'s input is refused before it is opened: opening a FIFO
// would wait for a writer (the command is bounded by `timeout` so that a regression fails
// instead of hanging).
TEST(CliCorpus, MipInputThatIsNotARegularFileIsAnErrorNotAHang) {
    const fs::path dir = test::temp_dir();
    const fs::path fifo = dir / "pipe.png", folder = dir / "folder.png", out = dir / "out";
    ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
    fs::create_directories(folder);
    fs::create_directories(out);
    for (const auto& [input, message] :
         {std::pair{fifo, ": not a regular file"}, std::pair{folder, ": is a folder, not an image file"}}) {
        SCOPED_TRACE(input.string());
        const auto r =
            texgraph_timed(20, "mip " + quote(input.string()) + " -o " + quote((out / "m.exr").string()));
        EXPECT_EQ(r.status, kExitBadInput) << r.err;
        EXPECT_TRUE(contains(r.err, input.string() + message)) << r.err;
        EXPECT_EQ(list_dir(out), std::vector<std::string>{});
    }
}

TEST(CliCorpus, UnreadableGraphImageAndObjFilesAreLocatedErrorsAndWriteNothing) {
    const fs::path dir = test::temp_dir();
    const fs::path out = dir / "out";
    fs::create_directories(out);
    // Writable for uid 65534 too, should the child have to switch to it.
    fs::permissions(dir, fs::perms::all);
    fs::permissions(out, fs::perms::all);
    const fs::path graph = dir / "graph.json", image_graph = dir / "image.json", photo = dir / "photo.png",
                   mesh = dir / "mesh.obj";
    fs::copy_file(kSourceDir / "samples" / "marble.json", graph);
    write_file(image_graph, R"({
  "texgraph": 1,
  "nodes": {
    "photo": {"type": "image", "path": "photo.png"}
  },
  "outputs": {"albedo": "photo"}
})");
    fs::copy_file(kSourceDir / "python-free-tests" / "data" / "images" / "rgb8.png", photo);
    write_file(mesh, "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n");

    struct Case {
        std::vector<std::string> args;
        std::string output;   // what the command writes when it can read its input
        std::string message;  // a substring of stderr when it cannot
    };
    const std::string marble = (kSourceDir / "samples" / "marble.json").string();
    const std::vector<Case> cases = {
        {{"bake", graph.string(), "--size", "16", "-o", (out / "a.png").string()},
         "a.png",
         graph.string() + ": cannot open the graph file: permission denied"},
        {{"validate", graph.string()},
         "",
         graph.string() + ": cannot open the graph file: permission denied"},
        {{"bake", image_graph.string(), "--size", "16", "-o", (out / "b.png").string()},
         "b.png",
         image_graph.string() +
             ":4:40: error: node 'photo' (image): field 'path' cannot load photo.png: cannot open the file: "
             "permission denied"},
        {{"mip", photo.string(), "-o", (out / "c.exr").string()},
         "c.exr",
         photo.string() + ": cannot open the file: permission denied"},
        {{"preview", "--mesh", mesh.string(), "--graph", marble, "--texture-size", "16", "--size", "16x16",
          "-o", (out / "d.png").string()},
         "d.png",
         "--mesh: " + mesh.string() + ": cannot open the file: permission denied"},
    };

    for (const fs::path& p : {graph, photo, mesh}) fs::permissions(p, fs::perms::none);
    for (const auto& c : cases) {
        SCOPED_TRACE(c.args[0] + " " + c.args[1]);
        const auto r = texgraph_unprivileged(c.args, dir);
        EXPECT_EQ(r.status, kExitBadInput) << r.err;
        EXPECT_TRUE(contains(r.err, c.message)) << "stderr:\n" << r.err;
        EXPECT_EQ(r.out, "");
        EXPECT_EQ(list_dir(out), std::vector<std::string>{}) << "a failed command left files behind";
    }

    // The same commands, the same process rights, the files readable again: they succeed, so
    // the errors above came from the mode bits alone.
    for (const fs::path& p : {graph, photo, mesh})
        fs::permissions(p, fs::perms::owner_read | fs::perms::group_read | fs::perms::others_read);
    for (const auto& c : cases) {
        SCOPED_TRACE(c.args[0] + " " + c.args[1] + " (readable)");
        const auto r = texgraph_unprivileged(c.args, dir);
        EXPECT_EQ(r.status, kExitOk) << r.err;
        if (!c.output.empty()) {
            EXPECT_TRUE(fs::is_regular_file(out / c.output)) << c.output;
        }
    }
}

TEST(Cli, ValidateOfSeveralFilesReportsEachAndFailsIfAnyFails) {
    const fs::path good = kSourceDir / "samples" / "marble.json";
    const fs::path bom = kSourceDir / "python-free-tests" / "data" / "good" / "byte_order_mark.json";
    const auto ok = texgraph("validate " + quote(good.string()) + " " + quote(bom.string()));
    EXPECT_EQ(ok.status, kExitOk) << ok.err;
    EXPECT_TRUE(contains(ok.out, good.string() + ": ok")) << ok.out;
    EXPECT_TRUE(contains(ok.out, bom.string() + ": ok")) << ok.out;
    const fs::path bad = kBadDir / "cycle.json";
    const auto mixed = texgraph("validate " + quote(good.string()) + " " + quote(bad.string()));
    EXPECT_EQ(mixed.status, kExitBadInput);
    EXPECT_TRUE(contains(mixed.out, good.string() + ": ok")) << mixed.out;
    EXPECT_TRUE(contains(mixed.err, bad.string() + ":")) << mixed.err;
}

// --- Samples ------------------------------------------------------------------------------

TEST(Cli, EverySampleBakesToPng) {
    const fs::path samples = kSourceDir / "samples";
    std::vector<fs::path> graphs;
    if (fs::is_directory(samples))
        for (const auto& e : fs::directory_iterator(samples))
            if (e.path().extension() == ".json") graphs.push_back(e.path());
    std::sort(graphs.begin(), graphs.end());
    if (graphs.empty()) GTEST_SKIP() << "no samples/*.json yet";

    for (const auto& graph : graphs) {
        SCOPED_TRACE(graph.filename().string());
        // The outputs the bake must write, from the graph itself.
        Diagnostics diags(graph.string());
        const auto program = compile_text(read_file(graph), graph.string(), builtin_nodes(), diags);
        ASSERT_NE(program, nullptr) << diags.format();

        const fs::path out = fs::path(test::temp_dir()) / "out";
        const auto r = texgraph("bake " + quote(graph.string()) + " --size 64 -q -o " +
                                quote((out / "{output}.png").string()));
        ASSERT_EQ(r.status, kExitOk) << r.err;
        std::vector<std::string> expected;
        for (const auto& o : program->outputs()) {
            expected.push_back(o.name + ".png");
            const Image img = read_ok(out / (o.name + ".png"));
            EXPECT_EQ(img.width(), 64);
            EXPECT_EQ(img.height(), 64);
            EXPECT_EQ(img.channels(), o.type == ValueType::Color ? 3 : 1) << o.name;
        }
        for (const auto& p : program->packs()) {  // and one per packed image (docs/materials.md)
            expected.push_back(p.name + ".png");
            EXPECT_EQ(read_ok(out / (p.name + ".png")).channels(), static_cast<int>(p.channels.size()))
                << p.name;
        }
        std::sort(expected.begin(), expected.end());
        EXPECT_EQ(list_dir(out), expected)
            << "exactly one file per output and packed image, no temporary files";
    }
}

// --- Baking -------------------------------------------------------------------------------

TEST(Cli, BakeWritesEveryOutputOfAMultiOutputGraph) {
    const fs::path dir = test::temp_dir();
    const std::string graph = material_graph(dir);
    const auto r = texgraph("bake " + quote(graph) + " --size 32x16 -o " +
                            quote((dir / "maps" / "{output}.exr").string()));
    ASSERT_EQ(r.status, kExitOk) << r.err;
    EXPECT_TRUE(contains(r.out, "albedo.exr")) << r.out;
    EXPECT_TRUE(contains(r.out, "height.exr")) << r.out;
    EXPECT_EQ(list_dir(dir / "maps"), (std::vector<std::string>{"albedo.exr", "height.exr"}));
    const Image albedo = read_ok(dir / "maps" / "albedo.exr");
    const Image height = read_ok(dir / "maps" / "height.exr");
    EXPECT_EQ(albedo.width(), 32);
    EXPECT_EQ(albedo.height(), 16);
    EXPECT_EQ(albedo.channels(), 3);
    EXPECT_EQ(height.width(), 32);
    EXPECT_EQ(height.height(), 16);
    EXPECT_EQ(height.channels(), 1);
}

TEST(Cli, BakeOfOneNamedOutputWritesOnlyIt) {
    const fs::path dir = test::temp_dir();
    const std::string graph = material_graph(dir);
    const fs::path out = dir / "out";
    fs::create_directories(out);
    const auto r = texgraph("bake " + quote(graph) + " --size 16 -q --output height -o " +
                            quote((out / "h.exr").string()));
    ASSERT_EQ(r.status, kExitOk) << r.err;
    EXPECT_EQ(list_dir(out), std::vector<std::string>{"h.exr"});
    EXPECT_EQ(read_ok(out / "h.exr").channels(), 1);

    const auto bad =
        texgraph("bake " + quote(graph) + " --size 16 --output heigth -o " + quote((out / "x.exr").string()));
    EXPECT_EQ(bad.status, kExitBadInput);
    EXPECT_TRUE(contains(bad.err, "the graph has no output 'heigth' (it has: albedo, height)")) << bad.err;
    EXPECT_EQ(list_dir(out), std::vector<std::string>{"h.exr"});
}

TEST(Cli, BakeToOneFileOfAMultiOutputGraphWritesItsFirstOutput) {
    const fs::path dir = test::temp_dir();
    const std::string graph = material_graph(dir);
    const fs::path out = dir / "out";
    fs::create_directories(out);
    const auto r =
        texgraph("bake " + quote(graph) + " --size 16 -o " + quote((out / "material.exr").string()));
    EXPECT_EQ(r.status, kExitOk) << r.err;
    EXPECT_TRUE(contains(r.err, "note: baking the first output 'albedo' only; put {output} in -o")) << r.err;
    EXPECT_TRUE(contains(r.err, "to bake 'height' too")) << r.err;
    EXPECT_EQ(list_dir(out), std::vector<std::string>{"material.exr"});
    EXPECT_EQ(read_ok(out / "material.exr").channels(), 3);  // albedo is the colour output
}

TEST(Cli, BakeWritesEachNamedOutputToItsOwnFileWhateverTheOrder) {
    // --output in the opposite order to the graph's outputs.
    const fs::path dir = test::temp_dir();
    const std::string graph = material_graph(dir);
    const fs::path out = dir / "out";
    const auto r = texgraph("bake " + quote(graph) + " --size 16 -q --output height --output albedo -o " +
                            quote((out / "{output}.png").string()));
    ASSERT_EQ(r.status, kExitOk) << r.err;
    EXPECT_EQ(read_ok(out / "height.png").channels(), 1);
    EXPECT_EQ(read_ok(out / "albedo.png").channels(), 3);
}

TEST(Cli, BakeOfSeveralNamedOutputsNeedsOutputPlaceholder) {
    const fs::path dir = test::temp_dir();
    const std::string graph = material_graph(dir);
    const fs::path out = dir / "out";
    fs::create_directories(out);
    const auto r = texgraph("bake " + quote(graph) + " --size 16 --output albedo --output height -o " +
                            quote((out / "material.exr").string()));
    EXPECT_EQ(r.status, kExitBadInput);
    EXPECT_TRUE(contains(r.err, "--output names 2 outputs but -o has no {output}")) << r.err;
    EXPECT_EQ(list_dir(out), std::vector<std::string>{});
}

TEST(Cli, BakeRejectsBitDepthTheFormatCannotStore) {
    const fs::path dir = test::temp_dir();
    const std::string graph = material_graph(dir);
    const fs::path out = dir / "out";
    fs::create_directories(out);
    const auto r = texgraph("bake " + quote(graph) + " --size 16 --bit-depth float -o " +
                            quote((out / "{output}.png").string()));
    EXPECT_EQ(r.status, kExitBadInput);
    EXPECT_TRUE(contains(r.err, "PNG cannot store --bit-depth float")) << r.err;
    EXPECT_EQ(list_dir(out), std::vector<std::string>{});

    const auto unknown = texgraph("bake " + quote(graph) + " --size 16 --bit-depth 12 -o " +
                                  quote((out / "{output}.png").string()));
    EXPECT_EQ(unknown.status, kExitBadInput);
    EXPECT_TRUE(contains(unknown.err, "--bit-depth: expected 8, 16, half or float, got '12'")) << unknown.err;
    EXPECT_EQ(list_dir(out), std::vector<std::string>{});
}

TEST(Cli, BakeRejectsBadSizes) {
    const fs::path dir = test::temp_dir();
    const std::string graph = material_graph(dir);
    const fs::path out = dir / "out";
    fs::create_directories(out);
    for (const std::string size : {"0", "abc", "10x", "x10", "70000", "65537x1", "-4", "1.5", "16x0", ""}) {
        SCOPED_TRACE("--size '" + size + "'");
        const auto r = texgraph("bake " + quote(graph) + " --size " + quote(size) + " -o " +
                                quote((out / "{output}.png").string()));
        EXPECT_EQ(r.status, kExitBadInput) << r.err;
        EXPECT_TRUE(contains(r.err, "--size: expected W, WxH or WxHxD with sides in [1, 65536]") ||
                    (size.empty() && !r.err.empty()))
            << r.err;
        EXPECT_EQ(list_dir(out), std::vector<std::string>{});
    }
}

TEST(Cli, BakeRejectsUnknownImageFormat) {
    const fs::path dir = test::temp_dir();
    const std::string graph = material_graph(dir);
    const fs::path out = dir / "out";
    fs::create_directories(out);
    const auto r =
        texgraph("bake " + quote(graph) + " --size 16 -o " + quote((out / "{output}.webq").string()));
    EXPECT_EQ(r.status, kExitBadInput);
    EXPECT_TRUE(contains(r.err, "unsupported image format")) << r.err;
    EXPECT_EQ(list_dir(out), std::vector<std::string>{});
}

TEST(Cli, BakeIsIdenticalForAnyThreadCountAndTileSize) {
    const fs::path dir = test::temp_dir();
    const std::string graph = material_graph(dir);
    // A size that no tile size divides, so edge tiles are partial.
    const std::map<std::string, std::string> runs = {
        {"t1", "--threads 1"},
        {"t2", "--threads 2"},
        {"tile7", "--tile-size 7"},
        {"tile7_t2", "--tile-size 7 --threads 2"},
    };
    for (const auto& [name, flags] : runs) {
        const auto r = texgraph("bake " + quote(graph) + " --size 67x45 --bit-depth float -q " + flags +
                                " -o " + quote((dir / name / "{output}.exr").string()));
        ASSERT_EQ(r.status, kExitOk) << flags << "\n" << r.err;
    }
    for (const std::string output : {"albedo", "height"}) {
        SCOPED_TRACE(output);
        const Image reference = read_ok(dir / "t1" / (output + ".exr"));
        EXPECT_EQ(reference.width(), 67);
        EXPECT_EQ(reference.height(), 45);
        // Not a constant image, or the comparison would prove nothing.
        ASSERT_FALSE(reference.empty());
        EXPECT_FALSE(std::all_of(reference.data(), reference.data() + reference.size(),
                                 [&](float v) { return v == reference.data()[0]; }));
        for (const auto& [name, flags] : runs) {
            if (name == "t1") continue;
            EXPECT_TRUE(identical(reference, read_ok(dir / name / (output + ".exr")))) << flags;
        }
    }
}

TEST(Cli, FailedBakeLeavesExistingOutputIntact) {
    const fs::path dir = test::temp_dir();
    const std::string graph = material_graph(dir);
    const fs::path out = dir / "out";
    fs::create_directories(out);
    const std::string previous = "previous contents, not an image";
    write_file(out / "albedo.png", previous);
    write_file(out / "height.png", previous);
    const std::string target = quote((out / "{output}.png").string());

    const std::vector<std::string> failing = {
        "bake " + quote((kBadDir / "out_of_range.json").string()) + " --size 16 -o " +
            quote((out / "height.png").string()),
        "bake " + quote((kBadDir / "truncated.json").string()) + " --size 16 -o " + target,
        "bake " + quote(graph) + " --size 0 -o " + target,
        "bake " + quote(graph) + " --size 16 --bit-depth float -o " + target,
        "bake " + quote(graph) + " --size 16 --output nope -o " + target,
    };
    for (const auto& args : failing) {
        SCOPED_TRACE(args);
        const auto r = texgraph(args);
        EXPECT_EQ(r.status, kExitBadInput) << r.err;
        EXPECT_EQ(read_file(out / "albedo.png"), previous);
        EXPECT_EQ(read_file(out / "height.png"), previous);
        EXPECT_EQ(list_dir(out), (std::vector<std::string>{"albedo.png", "height.png"}));
    }
}

TEST(Cli, BakeRefusesToOverwriteTheGraphFile) {
    const fs::path dir = test::temp_dir();
    const fs::path graph = dir / "g.png";
    const std::string text = R"({"texgraph": 1, "nodes": {"a": {"type": "perlin"}}, "outputs": {"a": "a"}})";
    write_file(graph, text);
    const auto r = texgraph("bake " + quote(graph.string()) + " --size 16 -o " + quote(graph.string()));
    EXPECT_EQ(r.status, kExitBadInput);
    EXPECT_TRUE(contains(r.err, "refusing to overwrite the graph file")) << r.err;
    EXPECT_EQ(read_file(graph), text);
}

TEST(Cli, BakeOfMissingGraphFileExits2) {
    const fs::path dir = test::temp_dir();
    const auto r = texgraph("bake " + quote((dir / "nope.json").string()) + " --size 16 -o " +
                            quote((dir / "x.png").string()));
    EXPECT_EQ(r.status, kExitBadInput);
    EXPECT_TRUE(contains(r.err, "nope.json: cannot open the graph file")) << r.err;
    EXPECT_EQ(list_dir(dir), std::vector<std::string>{});
}

// --- 3D bakes (their own suite, so that ctest runs them beside Cli) ------------------------

TEST(CliVolume, AtlasAndStackBakesWriteTheirImagesAndSidecar) {
    const fs::path dir = test::temp_dir();
    const std::string graph = material_graph(dir);
    const fs::path out = dir / "out";
    // 10 slices: 4 x 3 tiles of 12 x 8, the last two tiles unused.
    auto r = texgraph("bake " + quote(graph) + " --size 12x8x10 --bounds 0,0,0,2,1,1 -q -o " +
                      quote((out / "{output}.png").string()));
    ASSERT_EQ(r.status, kExitOk) << r.err;
    EXPECT_EQ(list_dir(out),
              (std::vector<std::string>{"albedo.png", "albedo.png.json", "height.png", "height.png.json"}));
    const Image albedo = read_ok(out / "albedo.png");
    EXPECT_EQ(albedo.width(), 4 * 12);
    EXPECT_EQ(albedo.height(), 3 * 8);
    EXPECT_EQ(albedo.channels(), 3);
    const auto side = nlohmann::json::parse(read_file(out / "albedo.png.json"));
    EXPECT_EQ(side["columns"], 4);
    EXPECT_EQ(side["rows"], 3);
    EXPECT_EQ(side["slices"], 10);
    EXPECT_EQ(side["tile_width"], 12);
    EXPECT_EQ(side["color_space"], "srgb");
    EXPECT_EQ(nlohmann::json::parse(read_file(out / "height.png.json"))["color_space"], "linear");
    EXPECT_EQ(side["bounds"][3], 2.0);
    EXPECT_EQ(albedo.pixel(3 * 12 + 5, 2 * 8 + 5)[0], 0.0f) << "unused tiles are 0";

    // A stack of the same volume: slice k of the stack is tile k of the atlas.
    const fs::path stack = dir / "stack";
    r = texgraph("bake " + quote(graph) +
                 " --size 12x8x10 --bounds 0,0,0,2,1,1 --volume-format stack "
                 "--output height --bit-depth float -q -o " +
                 quote((stack / "h.exr").string()));
    ASSERT_EQ(r.status, kExitOk) << r.err;
    std::vector<std::string> expected;
    for (int k = 0; k < 10; ++k) expected.push_back("h.z000" + std::to_string(k) + ".exr");
    EXPECT_EQ(list_dir(stack), expected);
    const Image height_atlas = read_ok(out / "height.png");
    const Image slice7 = read_ok(stack / "h.z0007.exr");
    ASSERT_EQ(slice7.width(), 12);
    for (int j = 0; j < 8; ++j)
        for (int i = 0; i < 12; ++i)  // 16-bit PNG against float EXR
            ASSERT_NEAR(height_atlas.pixel(3 * 12 + i, 1 * 8 + j)[0], slice7.pixel(i, j)[0], 1e-4);

    // The atlas joins a graph through a volume node (path relative to the graph file):
    // baked again over the same box, it gives the same atlas back.
    write_file(out / "resample.json", R"({"texgraph": 1, "tileable": false,
        "nodes": {"v": {"type": "volume", "path": "height.png", "wrap": "clamp"}}, "outputs": {"h": "v"}})");
    r = texgraph("bake " + quote((out / "resample.json").string()) +
                 " --size 12x8x10 --bounds 0,0,0,2,1,1 -q -o " + quote((dir / "again.png").string()));
    ASSERT_EQ(r.status, kExitOk) << r.err;
    const Image again = read_ok(dir / "again.png");
    ASSERT_EQ(again.width(), height_atlas.width());
    for (size_t i = 0; i < again.size(); ++i) ASSERT_NEAR(again.data()[i], height_atlas.data()[i], 1e-4) << i;
}

TEST(CliVolume, BakeRejectsBadVolumeInputsWithExit2AndWritesNothing) {
    const fs::path dir = test::temp_dir();
    const std::string graph = material_graph(dir);
    const fs::path out = dir / "out";
    fs::create_directories(out);
    const std::string g = "bake " + quote(graph) + " ";
    const std::string vdb = " -o " + quote((out / "v.vdb").string());
    const std::string png = " -o " + quote((out / "{output}.png").string());
    const std::vector<std::pair<std::string, std::string>> cases = {
        {g + "--size 16x16x0" + vdb, "--size: expected WxHxD with sides in [1, 65536] for a 3D bake"},
        {g + "--size 16x16x" + vdb, "--size: expected WxHxD"},
        {g + "--size 16x70000x4" + vdb, "--size: expected WxHxD"},
        {g + "--size 8x8x8 --bounds 0,0,0,1,1" + vdb, "--bounds: expected x0,y0,z0,x1,y1,z1"},
        {g + "--size 8x8x8 --bounds 1,0,0,0,1,1" + vdb, "x0 < x1, y0 < y1 and z0 < z1), got '1,0,0,0,1,1'"},
        {g + "--size 8x8x8 --bounds 0,0,0,1,1,nan" + vdb, "--bounds: expected"},
        {g + "--size 16 --bounds 0,0,0,1,1,1" + png, "--bounds: only 3D bakes take it"},
        {g + "--size 16" + vdb, "a .vdb volume needs a 3D --size WxHxD"},
        {g + "--size 8x8x8 --volume-format atlas" + vdb,
         "--volume-format atlas writes images (.exr, .png, .tif, ...), not .vdb"},
        {g + "--size 8x8x8 --volume-format vdb" + png, "--volume-format vdb writes .vdb files"},
        {g + "--size 8x8x8 --volume-format cube" + vdb,
         "--volume-format: expected vdb, atlas, stack or dds, got 'cube'"},
        {g + "--size 8x8x8 --vdb-half" + png, "--vdb-half: applies to .vdb output only"},
        {g + "--size 8x8x8 --vdb-tolerance -1" + vdb, "--vdb-tolerance: expected a number >= 0, got '-1'"},
        {g + "--size 8x8x8 --vdb-compression lz4" + vdb, "--vdb-compression: expected none, zip or blosc"},
        {g + "--size 8x8x8 --bit-depth half" + vdb, "--bit-depth: applies to atlas and stack output"},
        {g + "--size 8x8x8 --output height --output albedo" + " -o " + quote((out / "a.png").string()),
         "-o has no {output}"},
        {g + "--size 8x8x8 --bit-depth float" + png, "PNG cannot store --bit-depth float"},
    };
    for (const auto& [args, message] : cases) {
        SCOPED_TRACE(args);
        const auto r = texgraph(args);
        EXPECT_EQ(r.status, kExitBadInput) << r.err;
        EXPECT_TRUE(contains(r.err, message)) << r.err;
        EXPECT_EQ(list_dir(out), std::vector<std::string>{});
    }
}

TEST(CliVolume, AVolumeNodeWithAMissingFileIsALocatedErrorWithExit2) {
    const fs::path dir = test::temp_dir();
    const fs::path graph = dir / "uses_volume.json";
    write_file(graph,
               "{\"texgraph\": 1,\n \"nodes\": {\"v\": {\"type\": \"volume\",\n   \"path\": \"gone.vdb\"}},\n"
               " \"outputs\": {\"out\": \"v\"}}\n");
    const auto r =
        texgraph("bake " + quote(graph.string()) + " --size 8x8x8 -o " + quote((dir / "o.vdb").string()));
    EXPECT_EQ(r.status, kExitBadInput);
    EXPECT_TRUE(contains(r.err, graph.string() +
                                    ":3:12: error: node 'v' (volume): field 'path' cannot load " +
                                    (dir / "gone.vdb").string() + ": no such file"))
        << r.err;
    EXPECT_EQ(list_dir(dir), std::vector<std::string>{"uses_volume.json"});
}

// --- validate -----------------------------------------------------------------------------

TEST(Cli, ValidatePrintsEveryErrorWithLocation) {
    const fs::path dir = test::temp_dir();
    const fs::path graph = dir / "two_errors.json";
    write_file(graph, R"({
  "texgraph": 1,
  "nodes": {
    "base": {"type": "perlin", "sed": 7},
    "turb": {"type": "turbulence", "input": "base", "octaves": 40}
  },
  "outputs": {"height": "turb"}
}
)");
    const auto r = texgraph("validate " + quote(graph.string()));
    EXPECT_EQ(r.status, kExitBadInput);
    EXPECT_EQ(
        r.err,
        graph.string() +
            ":4:32: error: node 'base' (perlin): field 'sed' is not a field of 'perlin' (did you mean "
            "'seed'?)\n" +
            graph.string() +
            ":5:64: error: node 'turb' (turbulence): field 'octaves' must be an integer in [1, 16], got "
            "40\n");
    EXPECT_EQ(r.out, "");
}

TEST(Cli, ValidateAcceptsGoodGraph) {
    const fs::path dir = test::temp_dir();
    const std::string graph = material_graph(dir);
    const auto r = texgraph("validate " + quote(graph));
    EXPECT_EQ(r.status, kExitOk) << r.err;
    EXPECT_EQ(r.out, graph + ": ok (5 nodes, 2 outputs, tileable)\n");
    EXPECT_EQ(r.err, "");
    EXPECT_EQ(list_dir(dir), std::vector<std::string>{"material.json"}) << "validate writes nothing";

    const auto quiet = texgraph("validate -q " + quote(graph));
    EXPECT_EQ(quiet.status, kExitOk);
    EXPECT_EQ(quiet.out, "");
}

TEST(Cli, ValidatePrintsWarningsButSucceeds) {
    const fs::path dir = test::temp_dir();
    const fs::path graph = dir / "warn.json";
    write_file(
        graph,
        R"({"texgraph": 1, "nodes": {"a": {"type": "perlin", "frequency": 4.5}}, "outputs": {"a": "a"}})");
    const auto r = texgraph("validate " + quote(graph.string()));
    EXPECT_EQ(r.status, kExitOk) << r.err;
    EXPECT_TRUE(contains(
        r.err, graph.string() + ":1:64: warning: node 'a' (perlin): field 'frequency' is rounded to 5"))
        << r.err;
}

// --- nodes --------------------------------------------------------------------------------

TEST(Cli, NodesListsEveryRegisteredNode) {
    const auto r = texgraph("nodes");
    ASSERT_EQ(r.status, kExitOk) << r.err;
    for (const auto* t : builtin_nodes().all())
        EXPECT_TRUE(contains(r.out, t->name + " (" + t->group + ")")) << t->name;
}

TEST(Cli, NodesJsonDescribesEveryNodeAndField) {
    const auto r = texgraph("nodes --json");
    ASSERT_EQ(r.status, kExitOk) << r.err;
    nlohmann::json doc;
    ASSERT_NO_THROW(doc = nlohmann::json::parse(r.out)) << r.out;
    EXPECT_EQ(doc.value("texgraph", 0), 1);
    ASSERT_TRUE(doc.contains("nodes") && doc["nodes"].is_array());
    std::set<std::string> listed;
    for (const auto& n : doc["nodes"]) {
        ASSERT_TRUE(n.contains("name") && n["name"].is_string()) << n.dump();
        const std::string name = n["name"];
        SCOPED_TRACE(name);
        EXPECT_TRUE(n.contains("group") && n["group"].is_string() && !n["group"].get<std::string>().empty());
        EXPECT_TRUE(n.contains("description") && n["description"].is_string());
        ASSERT_TRUE(n.contains("fields") && n["fields"].is_array());
        for (const auto& f : n["fields"]) {
            EXPECT_TRUE(f.contains("name") && f["name"].is_string()) << f.dump();
            EXPECT_TRUE(f.contains("kind") && f["kind"].is_string()) << f.dump();
        }
        listed.insert(name);
        const NodeType* type = builtin_nodes().find(name);
        ASSERT_NE(type, nullptr) << "listed but not registered";
        EXPECT_EQ(n["fields"].size(), type->fields.size());
    }
    EXPECT_EQ(listed.size(), builtin_nodes().all().size());
}

TEST(Cli, NodesMarkdownHasASectionPerNode) {
    const auto r = texgraph("nodes --markdown");
    ASSERT_EQ(r.status, kExitOk) << r.err;
    EXPECT_EQ(r.out.rfind("# Node reference\n", 0), 0u) << r.out.substr(0, 200);
    for (const auto* t : builtin_nodes().all())
        EXPECT_TRUE(contains(r.out, "\n## " + t->name + "\n")) << t->name;

    EXPECT_EQ(texgraph("nodes --json --markdown").status, kExitBadInput);
}

TEST(Cli, NodesExamplePrintsAGraphThatCompilesAndShowsTheNode) {
    const auto r = texgraph("nodes --example fbm");
    ASSERT_EQ(r.status, kExitOk) << r.err;
    Diagnostics d("example.json");
    const auto p = compile_text(r.out, "example.json", builtin_nodes(), d);
    ASSERT_TRUE(p) << d.format() << r.out;
    EXPECT_TRUE(d.items().empty()) << d.format();  // no unused nodes, no warnings
    ASSERT_EQ(p->outputs().size(), 1u);
    EXPECT_EQ(p->outputs()[0].name, "out");
    ASSERT_GE(p->outputs()[0].source.node, 0);
    EXPECT_EQ(p->nodes()[static_cast<size_t>(p->outputs()[0].source.node)].type->name, "fbm");
    // Every node type but those reading files has one, and each compiles.
    for (const auto* t : builtin_nodes().all()) {
        if (needs_strings(*t)) continue;
        Diagnostics dt("example.json");
        EXPECT_TRUE(compile_text(example_graph(*t, {}, "", t->tileable), "example.json", builtin_nodes(), dt))
            << t->name << dt.format();
    }

    const auto unknown = texgraph("nodes --example perlinn");
    EXPECT_EQ(unknown.status, kExitBadInput);
    EXPECT_TRUE(contains(unknown.err, "unknown node type 'perlinn'")) << unknown.err;
    const auto file = texgraph("nodes --example volume");
    EXPECT_EQ(file.status, kExitBadInput);
    EXPECT_TRUE(contains(file.err, "node type 'volume' reads a file")) << file.err;
    EXPECT_TRUE(texgraph("nodes --example volume").out.empty());
}

// --- Regions and assemble (issue 10: bake one tile of a huge texture, then join) ----------

/// Pixels of two files, read as stored (no sRGB decoding), are the same bits.
void expect_same_pixels(const fs::path& a, const fs::path& b) {
    std::string error;
    const auto ia = read_image(a.string(), error);
    ASSERT_TRUE(ia) << error;
    const auto ib = read_image(b.string(), error);
    ASSERT_TRUE(ib) << error;
    ASSERT_EQ(ia->width(), ib->width());
    ASSERT_EQ(ia->height(), ib->height());
    ASSERT_EQ(ia->channels(), ib->channels());
    EXPECT_EQ(0, std::memcmp(ia->data(), ib->data(), ia->size() * sizeof(float))) << a << " vs " << b;
}

TEST(Assemble, RegionsJoinIntoTheOnePieceBakeBitForBit) {
    const fs::path dir = test::temp_dir();
    const std::string graph = material_graph(dir);
    for (const std::string ext : {"png", "exr"}) {
        SCOPED_TRACE(ext);
        ASSERT_EQ(texgraph("bake " + quote(graph) + " --size 50x30 -q -o " +
                           quote((dir / ("whole_{output}." + ext)).string()))
                      .status,
                  kExitOk);
        // Three regions of uneven sizes, baked by separate processes.
        const char* regions[] = {"0,0,20,30", "20,0,50,13", "20,13,50,30"};
        std::string tiles_albedo, tiles_height;
        for (int i = 0; i < 3; ++i) {
            const std::string out = (dir / ("r" + std::to_string(i) + "_{output}." + ext)).string();
            const auto r = texgraph("bake " + quote(graph) + " --size 50x30 -q --region " + regions[i] +
                                    " -o " + quote(out));
            ASSERT_EQ(r.status, kExitOk) << r.err;
            tiles_albedo += " " + quote((dir / ("r" + std::to_string(i) + "_albedo." + ext)).string());
            tiles_height += " " + quote((dir / ("r" + std::to_string(i) + "_height." + ext)).string());
        }
        std::string error;
        const auto info = read_image_info((dir / ("r1_albedo." + ext)).string(), error);
        ASSERT_TRUE(info) << error;
        EXPECT_EQ(info->width, 30);
        EXPECT_EQ(info->height, 13);
        EXPECT_EQ(info->texgraph.at("texgraph:region"), "20,0,50,13");
        EXPECT_EQ(info->texgraph.at("texgraph:size"), "50x30");
        for (const std::string output : {"albedo", "height"}) {
            const fs::path joined = dir / ("joined_" + output + "." + ext);
            const auto r = texgraph("assemble" + (output == "albedo" ? tiles_albedo : tiles_height) +
                                    " -q -o " + quote(joined.string()));
            ASSERT_EQ(r.status, kExitOk) << r.err;
            expect_same_pixels(joined, dir / ("whole_" + output + "." + ext));
            const auto ji = read_image_info(joined.string(), error);
            const auto wi = read_image_info((dir / ("whole_" + output + "." + ext)).string(), error);
            ASSERT_TRUE(ji && wi) << error;
            EXPECT_EQ(ji->srgb, wi->srgb);
            EXPECT_EQ(ji->depth, wi->depth);
            EXPECT_EQ(ji->texgraph.count("texgraph:region"), 0u);
            EXPECT_EQ(ji->texgraph.at("texgraph:output"), output);
            if (ext == "exr") {
                EXPECT_EQ(ji->tile_width, 64);  // EXR and TIFF are written tiled
            }
        }
    }
}

TEST(Assemble, RefusesTilesThatDoNotMakeOneImage) {
    const fs::path dir = test::temp_dir();
    const std::string graph = material_graph(dir);
    auto region = [&](const std::string& rg, const std::string& name) {
        const auto r = texgraph("bake " + quote(graph) + " --size 40x20 -q --output height --region " + rg +
                                " -o " + quote((dir / name).string()));
        ASSERT_EQ(r.status, kExitOk) << r.err;
    };
    region("0,0,20,20", "a.png");
    region("20,0,40,20", "b.png");
    region("10,0,30,20", "c.png");
    ASSERT_EQ(texgraph("bake " + quote(graph) + " --size 40x20 -q --output albedo --region 20,0,40,20 -o " +
                       quote((dir / "d.png").string()))
                  .status,
              kExitOk);
    ASSERT_EQ(texgraph("bake " + quote(graph) + " --size 40x20 -q --output height -o " +
                       quote((dir / "whole.png").string()))
                  .status,
              kExitOk);
    auto p = [&](const std::string& n) { return " " + quote((dir / n).string()); };
    const std::string out = (dir / "out.png").string();
    const struct {
        std::string tiles, message;
    } cases[] = {
        {p("a.png"), "the tiles cover 400 of the 800 pixels of the 40x20 image: some are missing"},
        {p("a.png") + p("b.png") + p("c.png"), "c.png: its region overlaps"},
        {p("a.png") + p("d.png"), "d.png: channel count 3 differs from"},
        {p("a.png") + p("whole.png"), "whole.png: is not a region of a bake"},
        {p("a.png") + p("missing.png"), "missing.png"},
    };
    for (const auto& c : cases) {
        const auto r = texgraph("assemble" + c.tiles + " -o " + quote(out));
        EXPECT_EQ(r.status, kExitBadInput) << c.tiles;
        EXPECT_TRUE(contains(r.err, c.message)) << r.err;
        EXPECT_FALSE(fs::exists(out));
    }
    const auto self =
        texgraph("assemble" + p("a.png") + p("b.png") + " -o " + quote((dir / "a.png").string()));
    EXPECT_EQ(self.status, kExitBadInput);
    EXPECT_TRUE(contains(self.err, "is one of the tiles")) << self.err;
    // And the two halves do make the whole.
    ASSERT_EQ(texgraph("assemble" + p("b.png") + p("a.png") + " -q -o " + quote(out)).status, kExitOk);
    expect_same_pixels(out, dir / "whole.png");
}

TEST(Assemble, BakeRefusesBadRegions) {
    const fs::path dir = test::temp_dir();
    const std::string graph = material_graph(dir);
    const std::string out = (dir / "{output}.png").string();
    const struct {
        std::string flags, message;
    } cases[] = {
        {"--size 64 --region 0,0,65,10", "--region: expected x0,y0,x1,y1 with 0 <= x0 < x1 <= 64"},
        {"--size 64 --region 5,5,5,9", "--region: expected"},
        {"--size 64 --region 1,2,3", "--region: expected"},
        {"--size 64 --region 0,0,8,8 --mips", "a region has no mip pyramid"},
        {"--size 8x8x8 --region 0,0,4,4", "--region: only 2D bakes"},
    };
    for (const auto& c : cases) {
        const auto r = texgraph("bake " + quote(graph) + " " + c.flags + " -o " + quote(out));
        EXPECT_EQ(r.status, kExitBadInput) << c.flags;
        EXPECT_TRUE(contains(r.err, c.message)) << c.flags << ": " << r.err;
    }
    const auto dds = texgraph("bake " + quote(graph) + " --size 64 --region 0,0,8,8 -o " +
                              quote((dir / "{output}.dds").string()));
    EXPECT_EQ(dds.status, kExitBadInput);
    EXPECT_EQ(list_dir(dir), std::vector<std::string>{"material.json"});
}

// --- Usage errors -------------------------------------------------------------------------

TEST(Cli, UsageErrorsExit2) {
    const fs::path dir = test::temp_dir();
    const std::string graph = material_graph(dir);
    const std::string png = quote((dir / "x.png").string());
    for (const std::string& args :
         {std::string(""), std::string("frobnicate"), std::string("bake"), std::string("validate"),
          "bake " + quote(graph), "bake " + quote(graph) + " -o " + png + " --threads -1",
          "bake " + quote(graph) + " -o " + png + " --tile-size 0",
          "bake " + quote(graph) + " -o " + png + " --no-such-flag",
          "validate " + quote(graph) + " --no-such-flag", std::string("nodes --xml"),
          std::string("nodes --json --markdown")}) {
        SCOPED_TRACE("texgraph " + args);
        const auto r = texgraph(args);
        EXPECT_EQ(r.status, kExitBadInput) << r.out << r.err;
        EXPECT_FALSE(r.err.empty());
    }
    EXPECT_EQ(list_dir(dir), std::vector<std::string>{"material.json"});
}

TEST(Cli, HelpAndVersionExit0) {
    const auto help = texgraph("--help");
    EXPECT_EQ(help.status, kExitOk) << help.err;
    EXPECT_TRUE(contains(help.out, "bake")) << help.out;
    const auto version = texgraph("--version");
    EXPECT_EQ(version.status, kExitOk) << version.err;
    EXPECT_TRUE(contains(version.out, "texgraph")) << version.out;
}

TEST(Cli, NonFiniteValuesAreReportedWithTheNodeThatMadeThem) {
    // x * 1e30 is finite; times 1e30 again overflows to infinity, and infinity minus itself
    // is NaN downstream. The node to blame is the one that made infinity from finite inputs.
    const fs::path dir = test::temp_dir();
    write_file(dir / "overflow.json", R"({
  "texgraph": 1,
  "tileable": false,
  "nodes": {
    "x": {"type": "position", "axis": "x"},
    "big": {"type": "multiply", "a": "x", "b": 1e30},
    "huge": {"type": "multiply", "a": "big", "b": 1e30},
    "diff": {"type": "subtract", "a": "huge", "b": "huge"}
  },
  "outputs": {"ok": "x", "height": "diff"}
})");
    const auto r = texgraph("bake " + quote((dir / "overflow.json").string()) + " --size 8 -o " +
                            quote((dir / "out" / "{output}.exr").string()));
    EXPECT_EQ(r.status, kExitBadInput) << r.err;
    EXPECT_TRUE(contains(r.err,
                         "overflow.json:7:5: error: node 'huge' (multiply): makes infinity from finite "
                         "inputs at pixel (0, 0) of output 'height'; nothing was written"))
        << r.err;
    EXPECT_FALSE(fs::exists(dir / "out" / "ok.exr")) << "no output is written, not even the finite one";
}

TEST(Cli, BakesRefuseToOverwriteTheFilesTheGraphReads) {
    const fs::path dir = test::temp_dir();
    fs::copy_file(kSourceDir / "python-free-tests/data/volume/noise16.vdb", dir / "in.vdb");
    write_file(dir / "reads.json", R"({"texgraph": 1, "nodes": {"v": {"type": "volume", "path": "in.vdb"}},
                                      "outputs": {"density": "v"}})");
    const auto before = fs::file_size(dir / "in.vdb");
    // (2D bakes run the same check, cli/common.cpp check_not_an_input.)
    const auto r = texgraph("bake " + quote((dir / "reads.json").string()) + " --size 8x8x8 -o " +
                            quote((dir / "in.vdb").string()));
    EXPECT_EQ(r.status, kExitBadInput) << r.err;
    EXPECT_TRUE(contains(r.err, "in.vdb: refusing to overwrite a file the graph reads (node 'v')")) << r.err;
    EXPECT_EQ(fs::file_size(dir / "in.vdb"), before);
}

}  // namespace
}  // namespace texgraph
