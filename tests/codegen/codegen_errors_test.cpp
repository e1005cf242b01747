// Bad inputs to robot_codegen: a clear message naming the file and the element, a non-zero
// exit status, and the output directory left exactly as it was.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>

namespace fs = std::filesystem;

namespace {

struct CommandResult {
  int status;
  std::string output;
};

CommandResult run(const std::string& command) {
  std::array<char, 512> buffer{};
  std::string output;
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  while (fgets(buffer.data(), buffer.size(), pipe) != nullptr) output += buffer.data();
  const int status = pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, output};
}

class CodegenErrors : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("codegen_errors_" + std::to_string(::getpid()));
    fs::create_directories(dir_ / "out");
    std::ofstream(dir_ / "out" / "sentinel.txt") << "untouched";
    write("options.yaml", "robot: toy\nbase: fixed\nframes: [tip]\n");
  }
  void TearDown() override { fs::remove_all(dir_); }

  void write(const std::string& name, const std::string& text) { std::ofstream(dir_ / name) << text; }

  // A valid two-link URDF with `replace` substituted for `what` (or appended inside <robot>).
  static std::string urdf(const std::string& extra = "", const std::string& joint_type = "revolute",
                          const std::string& mass = "1.0", const std::string& inertia = "0.1") {
    return "<robot name=\"toy\">\n"
           "  <link name=\"base\"/>\n"
           "  <link name=\"arm\"><inertial><mass value=\"" + mass + "\"/><inertia ixx=\"" + inertia +
           "\" ixy=\"0\" ixz=\"0\" iyy=\"0.1\" iyz=\"0\" izz=\"0.1\"/></inertial></link>\n"
           "  <link name=\"tip\"/>\n"
           "  <joint name=\"shoulder\" type=\"" + joint_type + "\"><parent link=\"base\"/><child link=\"arm\"/>"
           "<axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" effort=\"10\" velocity=\"1\"/></joint>\n"
           "  <joint name=\"tip_joint\" type=\"fixed\"><parent link=\"arm\"/><child link=\"tip\"/></joint>\n" +
           extra + "</robot>\n";
  }

  // Runs the generator and checks the failure contract; returns its message.
  std::string expect_failure(const std::string& urdf_name, const std::string& options_name = "options.yaml") {
    const CommandResult r = run(std::string(ROBOT_CODEGEN) + " --urdf " + (dir_ / urdf_name).string() + " --options " +
                      (dir_ / options_name).string() + " --out " + (dir_ / "out").string());
    EXPECT_EQ(r.status, 1) << r.output;
    std::vector<fs::path> left;
    for (const auto& e : fs::recursive_directory_iterator(dir_ / "out")) left.push_back(e.path());
    EXPECT_EQ(left.size(), 1u) << "the output directory changed";
    std::ifstream sentinel(dir_ / "out" / "sentinel.txt");
    std::string text;
    sentinel >> text;
    EXPECT_EQ(text, "untouched");
    return r.output;
  }

  fs::path dir_;
};

#define EXPECT_MENTIONS(message, ...)                                           \
  for (const char* needle : {__VA_ARGS__}) EXPECT_NE((message).find(needle), std::string::npos) \
      << "message should mention '" << needle << "': " << (message)

TEST_F(CodegenErrors, ValidInputSucceeds) {
  write("good.urdf", urdf());
  const CommandResult r = run(std::string(ROBOT_CODEGEN) + " --urdf " + (dir_ / "good.urdf").string() + " --options " +
                    (dir_ / "options.yaml").string() + " --out " + (dir_ / "out").string());
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(fs::exists(dir_ / "out" / "include" / "robots" / "toy" / "kernels.hpp"));
}

TEST_F(CodegenErrors, MissingFile) { EXPECT_MENTIONS(expect_failure("absent.urdf"), "absent.urdf", "not found"); }

TEST_F(CodegenErrors, MalformedXml) {
  write("bad.urdf", "<robot name=\"toy\"><link name=\"base\">");
  EXPECT_MENTIONS(expect_failure("bad.urdf"), "bad.urdf");
}

TEST_F(CodegenErrors, JointWithMissingParentLink) {
  write("bad.urdf", urdf("  <link name=\"x\"/><joint name=\"orphan\" type=\"fixed\"><parent link=\"nowhere\"/>"
                         "<child link=\"x\"/></joint>\n"));
  EXPECT_MENTIONS(expect_failure("bad.urdf"), "bad.urdf", "nowhere");
}

TEST_F(CodegenErrors, KinematicLoop) {
  write("bad.urdf", urdf("  <joint name=\"loop\" type=\"fixed\"><parent link=\"tip\"/><child link=\"arm\"/></joint>\n"));
  EXPECT_MENTIONS(expect_failure("bad.urdf"), "bad.urdf", "arm");
}

TEST_F(CodegenErrors, PlanarJoint) {
  write("bad.urdf", urdf("", "planar"));
  EXPECT_MENTIONS(expect_failure("bad.urdf"), "bad.urdf", "shoulder", "planar");
}

TEST_F(CodegenErrors, FloatingJointBelowTheRoot) {
  write("bad.urdf", urdf("", "floating"));
  EXPECT_MENTIONS(expect_failure("bad.urdf"), "bad.urdf", "shoulder", "floating");
}

TEST_F(CodegenErrors, NegativeMass) {
  write("bad.urdf", urdf("", "revolute", "-2.0"));
  EXPECT_MENTIONS(expect_failure("bad.urdf"), "bad.urdf", "arm", "mass");
}

TEST_F(CodegenErrors, ZeroMassWithInertia) {
  write("bad.urdf", urdf("", "revolute", "0.0"));
  EXPECT_MENTIONS(expect_failure("bad.urdf"), "bad.urdf", "arm", "mass");
}

TEST_F(CodegenErrors, InertiaNotPositiveDefinite) {
  write("bad.urdf", urdf("", "revolute", "1.0", "-0.1"));
  EXPECT_MENTIONS(expect_failure("bad.urdf"), "bad.urdf", "arm", "positive definite");
}

TEST_F(CodegenErrors, OptionsNameAFrameNotInTheUrdf) {
  write("good.urdf", urdf());
  write("frame.yaml", "robot: toy\nbase: fixed\nframes: [hand]\n");
  EXPECT_MENTIONS(expect_failure("good.urdf", "frame.yaml"), "good.urdf", "hand");
}

TEST_F(CodegenErrors, OptionsGiveAPointFrameABadParentNameOrTranslation) {
  write("good.urdf", urdf());
  write("parent.yaml", "robot: toy\nbase: fixed\nframes:\n  - {name: tool, parent: hand, translation: [0, 0, 0.1]}\n");
  EXPECT_MENTIONS(expect_failure("good.urdf", "parent.yaml"), "good.urdf", "tool", "hand");
  write("name.yaml", "robot: toy\nbase: fixed\nframes:\n  - {name: tip, parent: arm, translation: [0, 0, 0.1]}\n");
  EXPECT_MENTIONS(expect_failure("good.urdf", "name.yaml"), "good.urdf", "tip", "already");
  write("size.yaml", "robot: toy\nbase: fixed\nframes:\n  - {name: tool, parent: arm, translation: [0, 0.1]}\n");
  EXPECT_MENTIONS(expect_failure("good.urdf", "size.yaml"), "size.yaml", "translation");
}

TEST_F(CodegenErrors, OptionsLockAJointNotInTheUrdf) {
  write("good.urdf", urdf());
  write("lock.yaml", "robot: toy\nbase: fixed\nlocked_joints: {elbow: 0.5}\n");
  EXPECT_MENTIONS(expect_failure("good.urdf", "lock.yaml"), "good.urdf", "elbow");
}

TEST_F(CodegenErrors, OptionsLockAJointOutsideItsLimits) {
  write("good.urdf", urdf());
  write("lock.yaml", "robot: toy\nbase: fixed\nlocked_joints: {shoulder: 50}\n");
  EXPECT_MENTIONS(expect_failure("good.urdf", "lock.yaml"), "shoulder", "outside its limits");
}

// Names that would not compile as the generated code's identifiers, or that would define it twice.
TEST_F(CodegenErrors, OptionsNameGeneratedCodeWithoutAnIdentifier) {
  write("dash.urdf", urdf("  <link name=\"tool-tip\"/>\n  <joint name=\"tool_joint\" type=\"fixed\"><parent link=\"arm\"/>"
                          "<child link=\"tool-tip\"/></joint>\n"));
  write("robot.yaml", "robot: my-robot\nbase: fixed\n");
  EXPECT_MENTIONS(expect_failure("dash.urdf", "robot.yaml"), "robot.yaml:1", "my-robot", "identifier");
  write("frame.yaml", "robot: toy\nbase: fixed\nframes: [tool-tip]\n");
  EXPECT_MENTIONS(expect_failure("dash.urdf", "frame.yaml"), "frame.yaml", "tool-tip", "parent: tool-tip");
  write("set.yaml", "robot: toy\nbase: fixed\ncontacts:\n  - {name: c, frame: tip, type: 3d}\n"
                    "contact_sets:\n  - {name: one point, contacts: [c]}\n");
  EXPECT_MENTIONS(expect_failure("dash.urdf", "set.yaml"), "set.yaml:6", "one point");
  write("twice.yaml", "robot: toy\nbase: fixed\ncontacts:\n  - {name: c, frame: tip, type: 3d}\n"
                      "contact_sets:\n  - {name: s, contacts: [c]}\n  - {name: s, contacts: [c]}\n");
  EXPECT_MENTIONS(expect_failure("dash.urdf", "twice.yaml"), "twice.yaml:7", "'s' is defined twice");
}

TEST_F(CodegenErrors, OptionsOfTheWrongShape) {
  write("good.urdf", urdf());
  write("locked.yaml", "robot: toy\nbase: fixed\nlocked_joints: [shoulder]\n");
  EXPECT_MENTIONS(expect_failure("good.urdf", "locked.yaml"), "locked.yaml:3", "locked_joints is a map");
  write("angle.yaml", "robot: toy\nbase: fixed\nlocked_joints: {shoulder: up}\n");
  EXPECT_MENTIONS(expect_failure("good.urdf", "angle.yaml"), "angle.yaml:3", "shoulder", "must be a number");
  write("contact.yaml", "robot: toy\nbase: fixed\ncontacts:\n  - tip\n");
  EXPECT_MENTIONS(expect_failure("good.urdf", "contact.yaml"), "contact.yaml:4", "{name, frame, type}");
}

TEST_F(CodegenErrors, OptionsWithUnknownKeyOrBadContactType) {
  write("good.urdf", urdf());
  write("typo.yaml", "robot: toy\nbase: fixed\nframez: [tip]\n");
  EXPECT_MENTIONS(expect_failure("good.urdf", "typo.yaml"), "typo.yaml", "framez");
  write("contact.yaml", "robot: toy\nbase: fixed\ncontacts:\n  - {name: c, frame: tip, type: 2d}\n");
  EXPECT_MENTIONS(expect_failure("good.urdf", "contact.yaml"), "contact.yaml", "2d");
}

}  // namespace
