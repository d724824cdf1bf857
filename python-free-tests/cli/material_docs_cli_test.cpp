// Material documents end to end through the `texgraph` binary: each profile writes its
// documents beside the textures, every file a document names exists relative to it, the
// report lists them, and bad usage is refused before anything is written.

#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <string>

#include "cli_util.hpp"
#include "test_util.hpp"

namespace texgraph {
namespace {

namespace fs = std::filesystem;
using test::quote;

const fs::path kMaterial =
    fs::path(test::source_dir()) / "python-free-tests" / "clients" / "full_material.json";

int texgraph(const std::string& args, std::string* output) {
    return test::run_command(quote(test::texgraph_binary()) + " " + args, output);
}

/// The files a document names: glTF image URIs, MaterialX `file` values, USD asset paths,
/// Godot ext_resource paths.
std::set<std::string> referenced_files(const fs::path& doc) {
    const std::string text = test::read_file(doc);
    std::set<std::string> files;
    const std::string ext = doc.extension().string();
    if (ext == ".gltf") {
        const nlohmann::json gltf = nlohmann::json::parse(text);
        for (const auto& image : gltf["images"]) files.insert(image["uri"]);
        return files;
    }
    const std::regex pattern(ext == ".mtlx"   ? R"re(type="filename" value="([^"]+)")re"
                             : ext == ".usda" ? R"re(asset inputs:file = @([^@]+)@)re"
                                              : R"re(path="([^"]+)")re");
    for (auto it = std::sregex_iterator(text.begin(), text.end(), pattern); it != std::sregex_iterator();
         ++it)
        files.insert((*it)[1]);
    return files;
}

TEST(MaterialDocsCli, EveryProfileWritesItsDocumentsOnFilesThatExist) {
    const fs::path dir = test::temp_dir();
    struct Case {
        std::string profile, out;
        std::set<std::string> documents;
    };
    const std::vector<Case> cases = {
        {"gltf", "gltf/", {"rock.gltf", "rock.glb", "rock.mtlx", "rock.usda"}},
        {"unreal", "unreal/{output}.tga", {"rock.mtlx", "rock.usda"}},
        {"unity", "unity/maps/{output}.png", {"rock.mtlx", "rock.usda"}},
        {"godot", "godot/", {"rock.tres", "rock.mtlx", "rock.usda"}},
        {"blender", "blender/", {"rock.mtlx", "rock.usda"}},
    };
    for (const Case& c : cases) {
        SCOPED_TRACE(c.profile);
        const fs::path report = dir / (c.profile + ".json");
        std::string log;
        ASSERT_EQ(texgraph("bake " + quote(kMaterial.string()) + " --size 16 -q --name rock --profile " +
                               c.profile + (c.profile == "gltf" ? " --glb" : "") + " --materialx --usd -o " +
                               quote((dir / c.out).string()) + " --report " + quote(report.string()),
                           &log),
                  0)
            << log;
        const fs::path folder = (dir / c.out).parent_path();
        const nlohmann::json job = nlohmann::json::parse(test::read_file(report))["jobs"][0];
        std::set<std::string> listed;
        for (const auto& d : job["documents"])
            listed.insert(fs::path(d["path"].get<std::string>()).filename());
        EXPECT_EQ(listed, c.documents);
        for (const std::string& name : c.documents) {
            SCOPED_TRACE(name);
            ASSERT_TRUE(fs::exists(folder / name));
            if (name.ends_with(".glb")) continue;
            const auto files = referenced_files(folder / name);
            EXPECT_GE(files.size(), 4u);  // albedo, normal, roughness (or ORM), ... of every profile
            for (const std::string& f : files) EXPECT_TRUE(fs::is_regular_file(folder / f)) << f;
        }
    }
}

TEST(MaterialDocsCli, RefusesDocumentsItCannotWriteAndWritesNothing) {
    const fs::path dir = test::temp_dir();
    struct Case {
        std::string flags, message;
    };
    const std::vector<Case> cases = {
        {"--profile unity --glb", "texgraph: error: --glb: only --profile gltf writes a glTF material"},
        {"--profile gltf --preview-mesh cube",
         "texgraph: error: --preview-mesh: expected sphere or plane, got 'cube'"},
        {"--materialx",
         "texgraph: error: --materialx: a material document needs the textures of an export profile"},
        {"--usd", "texgraph: error: --usd: a material document needs the textures of an export profile"},
    };
    int n = 0;
    for (const Case& c : cases) {
        SCOPED_TRACE(c.flags);
        const fs::path out = dir / std::to_string(n++);
        std::string log;
        EXPECT_EQ(texgraph("bake " + quote(kMaterial.string()) + " --size 16 " + c.flags + " -o " +
                               quote((out / "{output}.png").string()),
                           &log),
                  2)
            << log;
        EXPECT_EQ(log.rfind(c.message, 0), 0u) << log;
        EXPECT_FALSE(fs::exists(out));
    }
    // glTF images are PNG or JPEG: Targa textures get no .gltf (a note), and --glb is refused.
    std::string log;
    ASSERT_EQ(texgraph("bake " + quote(kMaterial.string()) + " --size 16 --name rock --profile gltf -o " +
                           quote((dir / "tga" / "{output}.tga").string()),
                       &log),
              0)
        << log;
    EXPECT_NE(log.find("glTF 2.0 images are PNG or JPEG: no glTF material written"), std::string::npos)
        << log;
    EXPECT_FALSE(fs::exists(dir / "tga" / "rock.gltf"));
    EXPECT_EQ(texgraph("bake " + quote(kMaterial.string()) + " --size 16 --profile gltf --glb -o " +
                           quote((dir / "tga2" / "{output}.tga").string()),
                       &log),
              2);
    EXPECT_FALSE(fs::exists(dir / "tga2"));
}

}  // namespace
}  // namespace texgraph
