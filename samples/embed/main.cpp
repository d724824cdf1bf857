// Bakes a graph from another program, through texgraph's library: compile a graph file with
// a parameter override, list what it exposes, bake one output into memory, write it.
//
// Usage: embed GRAPH.json OUT.png [NAME=VALUE]

#include <cstdio>
#include <fstream>
#include <sstream>
#include <texgraph/texgraph.hpp>

int main(int argc, char** argv) {
    if (argc < 3) {
        std::fprintf(stderr, "usage: embed GRAPH.json OUT.png [NAME=VALUE]\n");
        return 2;
    }
    std::ifstream in(argv[1], std::ios::binary);
    std::stringstream text;
    text << in.rdbuf();
    if (!in) {
        std::fprintf(stderr, "embed: cannot read %s\n", argv[1]);
        return 2;
    }

    texgraph::CompileOptions options;
    if (argc > 3) {
        const std::string set = argv[3];
        const size_t eq = set.find('=');
        options.overrides.push_back({set.substr(0, eq), eq == std::string::npos ? "" : set.substr(eq + 1)});
    }
    texgraph::Diagnostics diags(argv[1]);  // messages name this file
    const auto program =
        texgraph::compile_text(text.str(), argv[1], texgraph::builtin_nodes(), diags, options);
    if (!program) {  // the same located messages `texgraph validate` prints
        std::fprintf(stderr, "%s", diags.format().c_str());
        return 2;
    }
    for (const auto& o : program->outputs())
        std::printf("output %s (%s, %s)\n", o.name.c_str(),
                    o.type == texgraph::ValueType::Color ? "color" : "float",
                    texgraph::color_space_name(o.color_space));

    texgraph::BakeOptions bake;
    bake.width = bake.height = 128;
    bake.outputs = {program->outputs().front().name};
    const auto images = texgraph::bake_2d(*program, bake);
    const texgraph::Image& image = images.front().image;
    double sum = 0;
    for (size_t i = 0; i < image.size(); ++i) sum += image.data()[i];
    std::printf("baked %s: %dx%d, %d channels, mean %.6f\n", bake.outputs[0].c_str(), image.width(),
                image.height(), image.channels(), sum / static_cast<double>(image.size()));

    texgraph::WriteOptions write;
    write.srgb = images.front().output->color_space == texgraph::ColorSpace::Srgb;
    std::string error;
    if (!texgraph::write_image(image, argv[2], write, error)) {
        std::fprintf(stderr, "embed: %s\n", error.c_str());
        return 1;
    }
    std::printf("wrote %s\n", argv[2]);
    return 0;
}
