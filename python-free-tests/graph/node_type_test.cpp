// Node metadata: a node type that reads a field it does not declare fails when it is
// registered, with the type's and the field's names, not later in a bake.

#include "graph/node_type.hpp"

#include <gtest/gtest.h>

#include <memory>
#include <stdexcept>
#include <string>

namespace texgraph {
namespace {

struct ZeroImpl final : NodeImpl {
    void eval(EvalContext&, const Block& b, const Value& out) const override {
        for (size_t i = 0; i < b.n; ++i) out.mutable_plane(0)[i] = 0.0f;
    }
};

NodeType scaled_type() {
    NodeType t;
    t.name = "scaled";
    t.group = "test";
    t.description = "zero, with a scale";
    t.fields = {number_field("scale", 1.0, 0.0, 10.0, "A scale."),
                enum_field("mode", "a", {"a", "b"}, "A mode."),
                input_field("input", InputType::Float, 0.0, "An input.")};
    return t;
}

std::string registration_error(NodeType t) {
    NodeRegistry r;
    try {
        r.add(std::move(t));
    } catch (const std::logic_error& e) {
        return e.what();
    }
    return "";
}

TEST(NodeRegistry, AcceptsATypeThatReadsOnlyItsDeclaredFields) {
    NodeType t = scaled_type();
    t.create = [](const NodeArgs& a) {
        (void)a.number("scale");
        (void)a.choice("mode");
        (void)a.input("input");
        return std::make_unique<ZeroImpl>();
    };
    EXPECT_EQ(registration_error(std::move(t)), "");
}

TEST(NodeRegistry, RefusesAMisspelledFieldInCreate) {
    NodeType t = scaled_type();
    t.create = [](const NodeArgs& a) {
        (void)a.number("sacle");
        return std::make_unique<ZeroImpl>();
    };
    EXPECT_EQ(
        registration_error(std::move(t)),
        "node type 'scaled': reads field 'sacle', which its type does not declare as a number, integer, "
        "bool or vector");
}

TEST(NodeRegistry, RefusesAFieldReadAsAnotherKind) {
    NodeType t = scaled_type();
    t.output_type = [](const NodeArgs& a) {
        return a.number("mode") > 0 ? ValueType::Color : ValueType::Float;
    };
    EXPECT_EQ(registration_error(std::move(t)),
              "node type 'scaled': reads field 'mode', which its type does not declare as a number, integer, "
              "bool or vector");
}

TEST(NodeRegistry, RefusesAMisspelledFieldInCheck) {
    NodeType t = scaled_type();
    t.check = [](const NodeArgs& a, NodeReporter& rep) {
        if (a.choice("mdoe") == "b") rep.warning("mode", "b");
    };
    EXPECT_EQ(registration_error(std::move(t)),
              "node type 'scaled': reads field 'mdoe', which its type does not declare as an enum or string");
}

TEST(NodeRegistry, RefusesATypeRegisteredTwice) {
    NodeRegistry r;
    r.add(scaled_type());
    EXPECT_THROW(r.add(scaled_type()), std::logic_error);
}

TEST(NodeArgs, NamesTheNodeWhenAReadMissesOnAPathTheDefaultsDoNotTake) {
    NodeArgs a;
    a.node_id = "turb";
    a.set_default(number_field("scale", 1.0, 0.0, 10.0, ""));
    EXPECT_EQ(a.number("scale"), 1.0);
    try {
        (void)a.input("scale");
        FAIL() << "no exception";
    } catch (const std::logic_error& e) {
        EXPECT_STREQ(e.what(),
                     "node 'turb': reads field 'scale', which its type does not declare as an input");
    }
}

}  // namespace
}  // namespace texgraph
