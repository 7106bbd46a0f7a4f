// The XML world format: strict rejection with file:line, includes and templates, lossless round trip.
#include "afford/world_xml.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>

#include "afford/error.hpp"

using namespace afford;
namespace fs = std::filesystem;

namespace {

// A fresh folder per test, removed afterwards.
class Xml : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("afford_xml_" + std::to_string(std::random_device{}()));
    fs::create_directories(dir_ / "lib");
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string write(const std::string& rel, const std::string& text) {
    const fs::path p = dir_ / rel;
    fs::create_directories(p.parent_path());
    std::ofstream(p) << text;
    return p.string();
  }
  // The message of the WorldFormatError that loading `rel` raises ("" when it loads).
  std::string error_of(const std::string& rel) {
    try {
      load_world_xml((dir_ / rel).string());
    } catch (const WorldFormatError& e) {
      return e.what();
    }
    return "";
  }
  fs::path dir_;
};

std::string world(const std::string& body) { return "<world version=\"1\">\n" + body + "\n</world>\n"; }
const char* kBox = R"(<object name="b" shape="box" size="0.3 0.3 0.3" pos="1 0 0.15" density="2400"/>)";

// The message names the place (file:line) and says what was expected.
::testing::AssertionResult names(const std::string& msg, const std::string& where, const std::string& what) {
  if (msg.find(where) == std::string::npos)
    return ::testing::AssertionFailure() << "location '" << where << "' missing: " << msg;
  if (msg.find(what) == std::string::npos) return ::testing::AssertionFailure() << "'" << what << "' missing: " << msg;
  return ::testing::AssertionSuccess();
}
#define EXPECT_ERROR(msg, where, what) EXPECT_TRUE(names((msg), (where), (what)))

}  // namespace

TEST_F(Xml, ReadsABasicWorld) {
  write("w.xml", world(std::string("<robot x=\"0.5\" yaw_deg=\"90\"/>\n") + kBox));
  const WorldSpec s = load_world_xml((dir_ / "w.xml").string());
  ASSERT_TRUE(s.robot.has_value());
  EXPECT_DOUBLE_EQ(s.robot->x, 0.5);
  EXPECT_NEAR(s.robot->yaw, M_PI / 2, 1e-15);
  ASSERT_EQ(s.objects.size(), 1u);
  EXPECT_EQ(s.objects[0].shapes[0].type, ShapeType::Box);
  EXPECT_DOUBLE_EQ(s.objects[0].density, 2400);
}

TEST_F(Xml, UnknownElement) {
  write("w.xml", world("<robot/>\n<teapot/>"));
  EXPECT_ERROR(error_of("w.xml"), "w.xml:3:", "unknown element <teapot>");
}

TEST_F(Xml, UnknownAttribute) {
  write("w.xml", world(R"(<object name="b" shape="box" size="1 1 1" pos="3 0 0.5" density="1" colour="1 0 0"/>)"));
  EXPECT_ERROR(error_of("w.xml"), "w.xml:2:", "unknown attribute 'colour'");
}

TEST_F(Xml, MissingRequiredAttribute) {
  write("w.xml", world(R"(<object name="b" shape="box" pos="3 0 0.5" density="1"/>)"));
  EXPECT_ERROR(error_of("w.xml"), "w.xml:2:", "needs the attribute 'size'");
  write("m.xml", world(R"(<object name="b" shape="sphere" radius="0.1" pos="3 0 0.1"/>)"));
  EXPECT_ERROR(error_of("m.xml"), "m.xml:2:", "exactly one of 'mass' (kg) and 'density'");
}

TEST_F(Xml, NonNumericNanInf) {
  for (const std::string v : {"abc", "nan", "inf", "-inf", "1e999", "0.3 x 0.3", "0.3,0.3"}) {
    write("w.xml", world(R"(<object name="b" shape="box" size=")" + v + R"(" pos="3 0 0.5" density="1"/>)"));
    EXPECT_ERROR(error_of("w.xml"), "w.xml:2:", "'size' must be 3") << v;
  }
}

TEST_F(Xml, NegativeOrZeroDimensions) {
  write("w.xml", world(R"(<object name="b" shape="box" size="0.3 -0.3 0.3" pos="3 0 0.5" density="1"/>)"));
  EXPECT_ERROR(error_of("w.xml"), "w.xml:2:", "positive lengths");
  write("z.xml", world(R"(<object name="s" shape="sphere" radius="0" pos="3 0 0.5" density="1"/>)"));
  EXPECT_ERROR(error_of("z.xml"), "z.xml:2:", "'radius' must be a positive length");
  write("d.xml", world(R"(<object name="s" shape="sphere" radius="0.1" pos="3 0 0.5" density="-5"/>)"));
  EXPECT_ERROR(error_of("d.xml"), "d.xml:2:", "'density' must be positive");
}

TEST_F(Xml, UnknownShape) {
  write("w.xml", world(R"(<object name="t" shape="torus" radius="0.1" pos="3 0 0.5" density="1"/>)"));
  EXPECT_ERROR(error_of("w.xml"), "w.xml:2:", "expected one of box, sphere, cylinder, capsule");
}

TEST_F(Xml, WrongDimensionForShape) {
  write("w.xml", world(R"(<object name="s" shape="sphere" radius="0.1" length="1" pos="3 0 0.5" density="1"/>)"));
  EXPECT_ERROR(error_of("w.xml"), "w.xml:2:", "a sphere takes no 'length'");
}

TEST_F(Xml, MalformedXml) {
  write("w.xml", "<world version=\"1\">\n<robot>\n</world>\n");
  EXPECT_ERROR(error_of("w.xml"), "w.xml:", "not well-formed XML");
  write("v.xml", "<world version=\"2\"/>");
  EXPECT_ERROR(error_of("v.xml"), "v.xml:1:", "expected 1");
}

TEST_F(Xml, IncludesAndTemplates) {
  write("lib/things.xml", R"(<library version="1">
  <template name="ball" label="sphere" shape="sphere" radius="0.1" density="2400"/>
</library>)");
  write("w.xml", world(R"(<include file="lib/things.xml"/>
<object name="a" use="ball" pos="1 0 0.1"/>
<object name="b" use="ball" radius="0.2" pos="2 0 0.2"/>)"));
  const WorldSpec s = load_world_xml((dir_ / "w.xml").string());
  ASSERT_EQ(s.objects.size(), 2u);
  EXPECT_EQ(s.objects[0].label, "sphere");
  EXPECT_DOUBLE_EQ(s.objects[0].shapes[0].dims[0], 0.1);
  EXPECT_DOUBLE_EQ(s.objects[1].shapes[0].dims[0], 0.2);
  write("u.xml", world(R"(<object name="a" use="nothing" pos="1 0 0.1"/>)"));
  EXPECT_ERROR(error_of("u.xml"), "u.xml:2:", "no template named 'nothing'");
}

TEST_F(Xml, IncludeCycle) {
  write("lib/a.xml", R"(<library version="1"><include file="b.xml"/></library>)");
  write("lib/b.xml", R"(<library version="1"><include file="a.xml"/></library>)");
  write("w.xml", world(R"(<include file="lib/a.xml"/>)"));
  EXPECT_ERROR(error_of("w.xml"), "b.xml:1:", "include cycle");
}

TEST_F(Xml, IncludeEscapingTheWorldsFolder) {
  write("w.xml", world(R"(<include file="../outside.xml"/>)"));
  EXPECT_ERROR(error_of("w.xml"), "w.xml:2:", "escapes the world's folder");
  write("abs.xml", world(R"(<include file="/etc/passwd"/>)"));
  EXPECT_ERROR(error_of("abs.xml"), "abs.xml:2:", "is absolute");
}

TEST_F(Xml, IncludeNameTooLongForTheFilesystem) {
  // Found by the fuzzer: a path component over NAME_MAX made std::filesystem throw past the reader.
  write("w.xml", world("<include file=\"lib/" + std::string(300, 'a') + ".xml\"/>"));
  EXPECT_ERROR(error_of("w.xml"), "w.xml:2:", "include: cannot");
}

TEST_F(Xml, MissingInclude) {
  write("w.xml", world(R"(<include file="lib/nope.xml"/>)"));
  EXPECT_ERROR(error_of("w.xml"), "w.xml:2:", "cannot read 'lib/nope.xml'");
}

TEST_F(Xml, IncludedRootMustBeLibrary) {
  write("lib/w2.xml", world(""));
  write("w.xml", world(R"(<include file="lib/w2.xml"/>)"));
  EXPECT_ERROR(error_of("w.xml"), "w2.xml:1:", "root must be <library>");
}

TEST_F(Xml, FileOverSizeLimit) {
  write("w.xml", world(std::string(kBox) + "\n<!--" + std::string(5 << 20, 'x') + "-->"));
  EXPECT_ERROR(error_of("w.xml"), "w.xml:0:", "over the limit");
}

TEST_F(Xml, NestingOverDepthLimit) {
  std::string deep;
  for (int i = 0; i < 20; ++i) deep += "<object>";
  for (int i = 0; i < 20; ++i) deep += "</object>";
  write("w.xml", world(deep));
  EXPECT_ERROR(error_of("w.xml"), "w.xml:2:", "over the limit of 8");
}

TEST_F(Xml, IncludeDepthLimit) {
  for (int i = 0; i < 10; ++i)
    write("lib/l" + std::to_string(i) + ".xml",
          "<library version=\"1\"><include file=\"l" + std::to_string(i + 1) + ".xml\"/></library>");
  write("lib/l10.xml", "<library version=\"1\"/>");
  write("w.xml", world(R"(<include file="lib/l0.xml"/>)"));
  EXPECT_ERROR(error_of("w.xml"), ".xml:1:", "includes nested 9 deep, over the limit of 8");
}

TEST_F(Xml, DuplicateNamesAndSecondRobot) {
  write("w.xml", world(std::string(kBox) + "\n" + kBox));
  EXPECT_ERROR(error_of("w.xml"), "w.xml:3:", "a second object named 'b'");
  write("r.xml", world("<robot/>\n<robot/>"));
  EXPECT_ERROR(error_of("r.xml"), "r.xml:3:", "a second <robot>");
}

TEST_F(Xml, OrientationChoicesAreExclusive) {
  write("w.xml",
        world(R"(<object name="b" shape="box" size="1 1 1" pos="3 0 0.5" yaw_deg="3" quat="1 0 0 0" density="1"/>)"));
  EXPECT_ERROR(error_of("w.xml"), "w.xml:2:", "at most one of 'rpy_deg', 'yaw_deg' and 'quat'");
  write("q.xml", world(R"(<object name="b" shape="box" size="1 1 1" pos="3 0 0.5" quat="2 0 0 0" density="1"/>)"));
  EXPECT_ERROR(error_of("q.xml"), "q.xml:2:", "unit quaternion");
}

TEST_F(Xml, Composite) {
  write("w.xml", world(R"(<object name="table" pos="2 0 0" mass="12">
  <shape type="box" size="1 0.6 0.04" pos="0 0 0.72"/>
  <shape type="capsule" radius="0.02" length="0.66" pos="0.45 0.25 0.35"/>
</object>)"));
  const WorldSpec s = load_world_xml((dir_ / "w.xml").string());
  ASSERT_EQ(s.objects[0].shapes.size(), 2u);
  EXPECT_TRUE(s.objects[0].composite());
  EXPECT_EQ(s.objects[0].shapes[1].type, ShapeType::Capsule);
  write(
      "bad.xml",
      world(
          R"(<object name="t" shape="box" size="1 1 1" pos="2 0 0.5" mass="1"><shape type="box" size="1 1 1"/></object>)"));
  EXPECT_ERROR(error_of("bad.xml"), "bad.xml:2:", "not both");
}

TEST_F(Xml, PhysicsElement) {
  write("w.xml", world(R"(<physics substeps="16" seed="7"/>)"));
  const WorldSpec s = load_world_xml((dir_ / "w.xml").string());
  EXPECT_EQ(s.physics.substeps, 16);
  EXPECT_EQ(s.physics.seed, 7u);
  write("b.xml", world(R"(<physics substeps="2.5"/>)"));
  EXPECT_ERROR(error_of("b.xml"), "b.xml:2:", "'substeps' must be an integer");
  write("c.xml", world(R"(<physics erp="7"/>)"));
  EXPECT_ERROR(error_of("c.xml"), "c.xml:2:", "erp must be in (0, 1]");
}

TEST_F(Xml, AbsurdValuesAndNonUtf8AreRefusedWithTheirLine) {
  // Issue 17's seventh reproduction: these passed the reader and ended in a raw ODE assertion or
  // a bare UnicodeDecodeError in Python.
  write("utf.xml", world(R"(<object name="b)"
                         "\xff\xfe"
                         R"(" shape="box" size="0.3 0.3 0.3" pos="1 0 0.15"/>)"));
  EXPECT_ERROR(error_of("utf.xml"), "utf.xml:2", "not UTF-8: byte 0xFF");
  write("overlong.xml", world(std::string(kBox) + "\n<!-- \xc0\xaf -->"));
  EXPECT_ERROR(error_of("overlong.xml"), "overlong.xml:3", "not UTF-8: byte 0xC0");
  write("ok.xml", world(R"(<object name="caf\xc3\xa9" shape="box" size="0.3 0.3 0.3" pos="1 0 0.15" density="9"/>)"));
  EXPECT_EQ(error_of("ok.xml"), "");
  write("r.xml", world(R"(<object name="s" shape="sphere" radius="1e-300" pos="1 0 1" density="2400"/>)"));
  EXPECT_ERROR(error_of("r.xml"), "r.xml:2", "from 1 mm to 1 km");
  write("d.xml", world(R"(<object name="s" shape="sphere" radius="0.1" pos="1 0 1" density="1e308"/>)"));
  EXPECT_ERROR(error_of("d.xml"), "d.xml:2", "density must be in [0.1, 1e5] kg/m^3");
  write("m.xml", world(R"(<object name="s" shape="sphere" radius="0.1" pos="1 0 1" mass="1e300"/>)"));
  EXPECT_ERROR(error_of("m.xml"), "m.xml:2", "mass must be in [0.001, 1e6] kg");
  write("g.xml", world(R"(<physics gravity="0 0 -1e300"/>)"));
  EXPECT_ERROR(error_of("g.xml"), "g.xml:2", "gravity must be 3 finite numbers (m/s^2) of magnitude at most 100");
  write("s.xml", world(R"(<physics substeps="2000000000"/>)"));
  EXPECT_ERROR(error_of("s.xml"), "s.xml:2", "substeps must be an integer in [1, 1000]");
  write("f.xml", world(R"(<physics substeps="2.5"/>)"));
  EXPECT_ERROR(error_of("f.xml"), "f.xml:2", "'substeps' must be an integer, got '2.5'");
  std::string many = R"(<object name="c" pos="1 0 0.1" density="100">)";
  for (int i = 0; i < 65; ++i) many += R"(<shape type="sphere" radius="0.05"/>)";
  write("many.xml", world(many + "</object>"));
  EXPECT_ERROR(error_of("many.xml"), "many.xml:2", "65 shapes, over the limit of 64");
}

TEST(XmlRoundTrip, ShippedWorldsAreLossless) {
  for (const char* name : {"empty_arena.xml", "simple_arena.xml", "complex_arena.xml"}) {
    const std::string path = std::string(AFFORD_WORLDS_DIR) + "/" + name;
    const WorldSpec s = load_world_xml(path);
    const std::string text = world_to_xml(s);
    const WorldSpec back = parse_world_xml(text, path);
    EXPECT_TRUE(back == s) << name;
    EXPECT_EQ(world_to_xml(back), text) << name;
    EXPECT_NO_THROW(World{s}) << name;
  }
}

TEST(XmlRoundTrip, ExactNumbersAndOddNames) {
  WorldSpec s;
  s.robot = RobotStart{0.1, -0.2, 0.3};
  ObjectSpec o;
  o.name = "a \"quoted\" <name> & more";
  o.label = "tab\there";
  o.shapes = {Shape{ShapeType::Capsule, {1.0 / 3.0, M_PI, 0}, Pose::from_rpy({0.1, 0.2, 0.3}, 0.4, 0.5, 0.6)},
              Shape{ShapeType::Sphere, {0.1, 0, 0}, {}}};
  o.pose = Pose::from_rpy({1.0 / 7.0, 2, 3}, 0.1, 0.2, 0.3);
  o.mass = 0.1 + 0.2;
  s.objects = {o};
  const WorldSpec back = parse_world_xml(world_to_xml(s), "mem.xml");
  EXPECT_TRUE(back == s);
}

TEST(XmlFuzzRegressions, NoCrash) {
  // Every input the fuzzer ever crashed on is kept here; each must parse or raise WorldFormatError.
  const fs::path dir(AFFORD_FUZZ_REGRESSIONS_DIR);
  if (!fs::exists(dir)) GTEST_SKIP() << "no regressions yet";
  for (const auto& entry : fs::directory_iterator(dir)) {
    std::ifstream in(entry.path(), std::ios::binary);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    try {
      const WorldSpec s = parse_world_xml(text, (dir / "input.xml").string());
      EXPECT_TRUE(parse_world_xml(world_to_xml(s), "rt.xml") == s) << entry.path();
    } catch (const WorldFormatError&) {
    }
  }
}
