// Hostile input at the core's boundaries: numbers printed so they read back, JSON that the
// library would accept silently (repeated keys) or refuse without saying where (1e999), integer
// fields beyond int, coordinates whose areas overflow, flat meshes of either orientation, and
// atomic writes that fail (the reason given, no temporary left behind).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <sstream>

#include "loom/core/errors.hpp"
#include "loom/core/format.hpp"
#include "loom/core/obj_io.hpp"
#include "loom/core/params_io.hpp"
#include "loom/core/soup.hpp"
#include "test_support.hpp"

using namespace loom;
using namespace loom::core;

namespace {

struct Small {
  int count = 1;
  double size = 0.5;
  Eigen::Vector3d g = Eigen::Vector3d::Zero();
};
template <class V>
void visit(V& v, Small& p) {
  v.field("count", p.count, Range::at_least(0), "", "a count");
  v.field("size", p.size, Range::positive(), "m", "a size");
  v.field("g", p.g, "m/s^2", "a vector");
}

// The ParseError of parsing `text`, whose message must contain `needle`.
ParseError parse_error(const std::string& text, const std::string& needle, bool comments = false) {
  try {
    parse_json_text(text, "in.json", comments);
  } catch (const ParseError& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    return e;
  }
  ADD_FAILURE() << "no error for " << text;
  return ParseError("", 0, "");
}

std::string config_error(const std::string& text) {
  Small s;
  try {
    read_params(parse_json_text(text, "in.json"), s);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

TriangleSoup parse(const std::string& text) {
  std::istringstream in(text);
  return parse_obj(in, "mesh.obj", {});
}


}  // namespace

TEST(Numbers, PrintedSoTheyReadBack) {
  EXPECT_EQ(num(1e-9), "1e-09");
  EXPECT_EQ(num(-0.0), "-0");
  EXPECT_EQ(num(0.1), "0.1");
  EXPECT_EQ(Range::positive().describe(), "(0, inf)");
  EXPECT_EQ(Range::closed(1e-7, 0.25).describe(), "[1e-07, 0.25]");
}

TEST(JsonReading, RepeatedKeysAreRefusedWithBothLines) {
  ParseError e = parse_error("{\n \"a\": 1,\n \"b\": {\"c\": 2,\n   \"c\": 3}\n}", "duplicate key 'b.c' (first at line 3, again at line 4)");
  EXPECT_EQ(e.line(), 4);
  parse_error("{\"list\": [{\"k\": 1}, {\"k\": 1, \"k\": 2}]}", "duplicate key 'list[1].k'");
  // the same key in different objects, and keys inside strings and comments, are fine
  EXPECT_NO_THROW(parse_json_text("{\"a\": {\"k\": 1}, \"b\": {\"k\": \"\\\"k\\\": 2\"}}", "in.json"));
  EXPECT_NO_THROW(parse_json_text("{\"a\": 1, // \"a\": 2\n \"b\": 2 /* \"a\" */}", "in.json", true));
  parse_error("{\"a\": 1, // note\n \"a\": 2}", "duplicate key 'a'", true);
}

TEST(JsonReading, NumbersBeyondADoubleNameLineAndKey) {
  ParseError e = parse_error("{\n  \"x\": {\n    \"y\": [1, 1e999]\n  }\n}", "x.y[1]: the number 1e999 is out of range");
  EXPECT_EQ(e.line(), 3);
  parse_error("{\"n\": -1e400}", "n: the number -1e400 is out of range");
  parse_error("{\"n\": 1" + std::string(400, '0') + "}", "n: the number 1000");
  EXPECT_NO_THROW(parse_json_text("{\"n\": 1e308, \"m\": 1e-400}", "in.json"));
}

TEST(JsonReading, IntegerFieldsSayTheirRealLimit) {
  EXPECT_NE(config_error("{\"count\": 9223372036854775808}").find("count: value 9223372036854775808 is out of range [0, 2147483647]"),
            std::string::npos) << config_error("{\"count\": 9223372036854775808}");
  EXPECT_NE(config_error("{\"count\": 2147483648}").find("out of range [0, 2147483647]"), std::string::npos);
  EXPECT_NE(config_error("{\"count\": -5}").find("value -5 is out of range [0, 2147483647]"), std::string::npos);
  EXPECT_NE(config_error("{\"count\": 18446744073709551615}").find("out of range"), std::string::npos);
  EXPECT_EQ(config_error("{\"count\": 2147483647}"), "(no error)");
  EXPECT_NE(config_error("{\"size\": 0}").find("size: value 0 is out of range (0, inf) m"), std::string::npos);
}

TEST(JsonReading, ArraysSayHowLongTheyAre) {
  EXPECT_NE(config_error("{\"g\": [0, 0]}").find("g: expected an array of 3 numbers, got an array of 2"), std::string::npos)
      << config_error("{\"g\": [0, 0]}");
  EXPECT_NE(config_error("{\"count\": []}").find("got an array of 0"), std::string::npos);
}

TEST(ObjOverflow, HugeMaterialCoordinatesNameTheVertexAndLine) {
  TriangleSoup s = parse("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1e300 0\nvt 0 1e300\nf 1/1 2/2 3/3\n");
  auto vs = validate_soup(s);
  ASSERT_EQ(vs.size(), 1u);
  EXPECT_EQ(vs[0].kind, "coordinate_overflow");
  EXPECT_EQ(vs[0].where, "vertex 1 (mesh.obj:2)");
  EXPECT_NE(vs[0].detail.find("material coordinate too large (1e+300)"), std::string::npos) << vs[0].detail;
  EXPECT_NE(vs[0].detail.find("face 0 (mesh.obj:7)"), std::string::npos) << vs[0].detail;
}

TEST(ObjOverflow, HugeWorldCoordinatesAreNotCalledNaNMaterial) {
  TriangleSoup s = parse("v 0 0 0\nv 1e300 0 0\nv 0 1e300 0\nf 1 2 3\n");
  auto vs = validate_soup(s);
  ASSERT_EQ(vs.size(), 1u) << format_violations(vs);
  EXPECT_EQ(vs[0].kind, "coordinate_overflow");
  EXPECT_EQ(vs[0].where, "vertex 1 (mesh.obj:2)");
  EXPECT_NE(vs[0].detail.find("world coordinate too large"), std::string::npos) << vs[0].detail;
}

TEST(ObjPlane, FlatMeshWithAFlippedFaceReportsOnlyTheOrientation) {
  // two triangles of a square, the second one flipped: their normals cancel exactly
  TriangleSoup s = parse("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3\nf 1 4 3\n");
  auto vs = validate_soup(s);
  ASSERT_EQ(vs.size(), 1u) << format_violations(vs);
  EXPECT_EQ(vs[0].kind, "inconsistent_orientation");
  EXPECT_FALSE(loom::test::has_violation(vs, "degenerate_material_triangle"));
}

TEST(ObjPlane, ClosedBoxIsNotFlatRatherThanDegenerate) {
  const std::string box = test::source_dir() + "/experiments/scenes/meshes/box.obj";
  EXPECT_THROW(read_obj_soup(box), MeshError);
  try {
    read_obj_soup(box);
  } catch (const MeshError& e) {
    EXPECT_NE(std::string(e.what()).find("is not flat"), std::string::npos) << e.what();
  }
}

TEST(ObjOptions, UvScaleMustBePositiveAndFinite) {
  for (double bad : {0.0, -1.0, std::nan(""), static_cast<double>(INFINITY)}) {
    ObjReadOptions opt;
    opt.uv_scale = bad;
    std::istringstream in("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    EXPECT_THROW(parse_obj(in, "mesh.obj", opt), Error) << bad;
  }
}

TEST(AtomicWrite, FailureGivesTheReasonAndLeavesNoTemporary) {
  const std::string dir = test::temp_dir();
  try {
    write_file_atomic(dir + "/missing/out.txt", "x");
    FAIL();
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("cannot write " + dir + "/missing/out.txt"), std::string::npos) << m;
    EXPECT_NE(m.find("No such file or directory"), std::string::npos) << m;
  }
  // renaming onto a non-empty directory fails after the temporary was written: it is removed
  std::filesystem::create_directories(dir + "/taken/inside");
  try {
    write_file_atomic(dir + "/taken", "x");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot rename"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(dir + "/taken.tmp"));
  write_file_atomic(dir + "/ok.txt", "hello");
  EXPECT_EQ(test::read_file(dir + "/ok.txt"), "hello");
  EXPECT_FALSE(std::filesystem::exists(dir + "/ok.txt.tmp"));
}
