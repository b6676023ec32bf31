// The rt binary as a user runs it: exit codes, messages, outputs, determinism across threads.
#include <fcntl.h>
#include <poll.h>
#include <pty.h>
#include <signal.h>
#include <spawn.h>
#include <sys/inotify.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include <ImfChannelList.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <gtest/gtest.h>
#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

#include "gltf_builder.h"
#include "image_compare.h"

namespace fs = std::filesystem;

namespace {

struct Result {
  int status = -1;
  std::string out, err;
};

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Starts rt with `args` as this process's child, its output discarded; the child's pid, or -1.
pid_t spawnRt(const std::vector<std::string>& args) {
  std::vector<std::string> all = {RT_BINARY};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, "/dev/null", O_WRONLY, 0);
  pid_t pid = -1;
  const int failed = posix_spawn(&pid, RT_BINARY, &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  return failed ? -1 : pid;
}

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string name = ::testing::UnitTest::GetInstance()->current_test_info()->name();
    // a parameterised test's name: one folder, not two
    std::replace(name.begin(), name.end(), '/', '_');
    dir_ = fs::temp_directory_path() / ("rt_cli_" + std::to_string(::getpid()) + "_" + name);
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  Result run(const std::string& args) {
    const fs::path outFile = dir_ / "stdout.txt", errFile = dir_ / "stderr.txt";
    const std::string command =
        std::string(RT_BINARY) + " " + args + " >" + outFile.string() + " 2>" + errFile.string();
    const int raw = std::system(command.c_str());
    Result r;
    r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
    r.out = slurp(outFile);
    r.err = slurp(errFile);
    return r;
  }

  fs::path write(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    std::ofstream(p, std::ios::binary) << text;
    return p;
  }

  fs::path dir_;
};

const char* kSmallScene = R"({
  "image": {"width": 48, "height": 36},
  "render": {"ambient": [0.1, 0.1, 0.1]},
  "materials": {"glass": {"transmit": [0.8, 0.8, 0.8], "reflect": [0.1, 0.1, 0.1], "diffuse": [0, 0, 0]},
                "floor": {"checker": {"color": [0.1, 0.1, 0.1], "size": 0.5}}},
  "lights": [{"type": "point", "position": [2, 4, 5]}],
  "objects": [{"type": "plane", "point": [0, -1, 0], "material": "floor"},
              {"type": "sphere", "material": "glass"},
              {"type": "triangles", "vertices": [[1, 0, -1], [2, 0, -1], [1.5, 1, -1]], "indices": [[0, 1, 2]]}]
})";

}  // namespace

TEST_F(Cli, HelpAndVersionExitZero) {
  const Result help = run("--help");
  EXPECT_EQ(help.status, 0);
  EXPECT_NE(help.out.find("render"), std::string::npos);
  const Result renderHelp = run("render --help");
  EXPECT_EQ(renderHelp.status, 0);
  EXPECT_NE(renderHelp.out.find("--max-depth"), std::string::npos);
  const Result version = run("--version");
  EXPECT_EQ(version.status, 0);
  EXPECT_NE(version.out.find(RT_VERSION), std::string::npos);
}

TEST_F(Cli, BadCommandLinesExitTwo) {
  const std::string scene = write("small.json", kSmallScene).string();
  const std::string png = " -o " + (dir_ / "x.png").string();
  ASSERT_EQ(run("render " + scene + png).status, 0);  // the scene itself is fine
  EXPECT_EQ(run("").status, 2);
  EXPECT_EQ(run("render").status, 2);
  for (const char* bad :
       {"--no-such-flag", "--width 0", "--width 40000", "--height -3", "--max-depth -1",
        "--max-depth 257", "--min-weight -1", "--min-weight nan", "--threads abc", "--threads 0",
        "--spp 0", "--aa fancy", "--aa-depth 7", "--aa-threshold inf", "--backend gpu",
        "--tri-test plucker", "--precision half", "--embree-quality ultra"}) {
    fs::remove(dir_ / "x.png");
    const Result r = run("render " + scene + png + " " + bad);
    EXPECT_EQ(r.status, 2) << bad << ": " << r.err;
    EXPECT_FALSE(fs::exists(dir_ / "x.png")) << bad;
  }
}

TEST_F(Cli, NaiveBackendReportsItsRayPrimitiveTests) {
  const fs::path scene = write("small.json", kSmallScene);
  const fs::path stats = dir_ / "stats.json";
  const Result r = run("render " + scene.string() +
                       " --backend naive --tri-test moller-trumbore --precision double -o " +
                       (dir_ / "n.png").string() + " --stats " + stats.string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("ray-primitive tests"), std::string::npos) << r.out;
  const auto j = nlohmann::json::parse(slurp(stats));
  EXPECT_EQ(j["backend"], "naive");
  // every camera ray × 3 primitives
  EXPECT_GE(j["primitive_tests"].get<uint64_t>(), uint64_t(48 * 36 * 3));
}

TEST_F(Cli, RendersAndReportsStats) {
  const fs::path scene = write("small.json", kSmallScene);
  const fs::path png = dir_ / "a.png", exr = dir_ / "a.exr", stats = dir_ / "stats.json";
  const Result r = run("render " + scene.string() + " -o " + png.string() + " -o " + exr.string() +
                       " --stats " + stats.string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_GT(fs::file_size(png), 100u);
  EXPECT_GT(fs::file_size(exr), 100u);
  EXPECT_NE(r.out.find("48x36"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("camera"), std::string::npos);
  EXPECT_NE(r.out.find("Mrays/s"), std::string::npos);
  const auto j = nlohmann::json::parse(slurp(stats));
  EXPECT_EQ(j["rays"]["camera"].get<int>(), 48 * 36);
  EXPECT_GT(j["rays"]["shadow"].get<int>(), 0);
  EXPECT_GT(j["rays"]["refraction"].get<int>(), 0);
  EXPECT_EQ(j["primitives"]["triangles"].get<int>(), 1);
  EXPECT_EQ(j["primitives"]["spheres"].get<int>(), 1);
  EXPECT_TRUE(j["seconds"].contains("bvh_build"));
}

// The start-up milestones come in the order the work happens, and each lies inside the run as the
// launcher saw it: causality, not speed. The only slack is the kernel's clock tick, to which the
// process's start time is known.
TEST_F(Cli, StatsGiveStartupMilestonesInOrder) {
  const fs::path scene = write("startup.json", kSmallScene);
  const fs::path stats = dir_ / "startup_stats.json";
  const auto wall = [] {
    return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch())
        .count();
  };
  const double tick = 1.0 / double(sysconf(_SC_CLK_TCK));
  const double before = wall();
  const pid_t pid = spawnRt(
      {"render", scene.string(), "-q", "-o", (dir_ / "s.png").string(), "--stats", stats.string()});
  ASSERT_GT(pid, 0);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  const double after = wall();
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "status " << status;
  const auto s = nlohmann::json::parse(slurp(stats))["startup"];
  const double command = s["command"], loaded = s["scene_loaded"], built = s["bvh_built"],
               tile = s["first_tile"], written = s["images_written"],
               tileUnix = s["first_tile_unix"];
  EXPECT_GE(command, 0.0);
  EXPECT_LE(command, loaded);
  EXPECT_LE(loaded, built);
  EXPECT_LE(built, tile);
  EXPECT_LE(tile, written);
  // The first tile finished while the launcher waited, and the process started after the launch.
  EXPECT_GE(tileUnix, before);
  EXPECT_LE(tileUnix, after);
  EXPECT_GE(tileUnix - tile, before - tick);
  // Nothing the process timed can have taken longer than the launcher waited for all of it.
  EXPECT_LE(written, after - before + tick);
}

TEST_F(Cli, DefaultOutputNameFollowsTheScene) {
  const fs::path scene = write("named.json", kSmallScene);
  // The default is out/<scene name>.png relative to the working directory.
  const std::string command = "cd " + dir_.string() + " && " + RT_BINARY +
                              " render named.json --quiet >" + (dir_ / "out.txt").string() +
                              " 2>&1";
  ASSERT_EQ(std::system(command.c_str()), 0) << slurp(dir_ / "out.txt");
  EXPECT_TRUE(fs::exists(dir_ / "out" / "named.png"));
  // --quiet keeps the stats line
  EXPECT_NE(slurp(dir_ / "out.txt").find("48x36"), std::string::npos);
}

TEST_F(Cli, OneAndTwoThreadsWriteIdenticalFiles) {
  const fs::path scene = write("small.json", kSmallScene);
  for (int threads : {1, 2}) {
    const std::string t = std::to_string(threads);
    const Result r = run("render " + scene.string() + " --quiet --threads " + t + " -o " +
                         (dir_ / (t + ".png")).string() + " -o " + (dir_ / (t + ".exr")).string());
    ASSERT_EQ(r.status, 0) << r.err;
  }
  EXPECT_EQ(slurp(dir_ / "1.png"), slurp(dir_ / "2.png"));
  EXPECT_EQ(slurp(dir_ / "1.exr"), slurp(dir_ / "2.exr"));
}

TEST_F(Cli, OverridesChangeTheRender) {
  const fs::path scene = write("small.json", kSmallScene);
  const fs::path stats = dir_ / "s.json";
  const Result r =
      run("render " + scene.string() + " --quiet --width 20 --height 10 --max-depth 0 -o " +
          (dir_ / "o.png").string() + " --stats " + stats.string());
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(slurp(stats));
  EXPECT_EQ(j["rays"]["camera"].get<int>(), 200);
  EXPECT_EQ(j["rays"]["reflection"].get<int>(), 0);
  EXPECT_GT(j["cut"]["max_depth"].get<int>(), 0);
}

TEST_F(Cli, BadSceneExitsTwoAndKeepsTheOldImage) {
  const fs::path scene = write("bad.json", R"({"objects": [{"type": "sphere", "radius": -1}]})");
  const fs::path png = dir_ / "keep.png";
  std::ofstream(png) << "precious";
  const Result r = run("render " + scene.string() + " -o " + png.string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("bad.json"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("/objects/0/radius"), std::string::npos) << r.err;
  EXPECT_EQ(slurp(png), "precious");
  // One line: the message, nothing else.
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
}

// Each mistake of a file is one line, located, and the exit status is still 2.
TEST_F(Cli, ThreeMistakesGiveThreeLocatedLines) {
  const fs::path scene = write("three.json", R"({"image": {"width": -4},
    "materials": {"red": {"difuse": [1, 0, 0]}},
    "objects": [{"type": "sphere", "material": "red"}, {"type": "cone"}]})");
  const Result r = run("render " + scene.string() + " -q -o " + (dir_ / "x.png").string());
  EXPECT_EQ(r.status, 2);
  const std::string at = "rt: " + scene.string() + ": ";
  EXPECT_EQ(r.err,
            at + "/image/width: must be in [1, 32768], got -4\n" + at +
                "/materials/red/difuse: unknown key \"difuse\"; did you mean \"diffuse\"?\n" + at +
                "/objects/1/type: unknown object type \"cone\"" +
                " (expected sphere, cylinder, box, plane, triangles, mesh)\n");
  EXPECT_FALSE(fs::exists(dir_ / "x.png"));
}

TEST_F(Cli, MoreThanTwentyMistakesStopAtTwenty) {
  std::string json = R"({"objects": [)";
  for (int i = 0; i < 30; ++i) json += std::string(i ? ", " : "") + R"({"type": "box", "max": 0})";
  const fs::path scene = write("many.json", json + "]}");
  const Result r = run("render " + scene.string() + " -q -o " + (dir_ / "x.png").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 21) << r.err;
  EXPECT_NE(r.err.find("rt: " + scene.string() + ": /objects/19/max: "), std::string::npos);
  EXPECT_EQ(r.err.find("/objects/20/"), std::string::npos) << r.err;
  EXPECT_NE(
      r.err.find("rt: " + scene.string() + ": more errors follow; only the first 20 are shown\n"),
      std::string::npos)
      << r.err;
}

// A bare OBJ renders as a glTF without camera and lights does: framed, lit by a headlight.
TEST_F(Cli, ObjFileRendersFramedAndLit) {
  const fs::path obj = fs::path(RT_SOURCE_DIR) / "scenes" / "icosahedron.obj";
  const fs::path exr = dir_ / "ico.exr";
  const Result r = run("render " + obj.string() + " -q --width 64 --height 48 -o " + exr.string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err, "");  // no warning: the headlight lights it
  const rt::Framebuffer image = rt::readExr(exr);
  ASSERT_EQ(image.width, 64);
  int lit = 0, left = 64, right = -1, top = 48, bottom = -1;
  for (int y = 0; y < 48; ++y)
    for (int x = 0; x < 64; ++x)
      if (image.at(x, y).x > 0.0f) {
        ++lit;
        left = std::min(left, x), right = std::max(right, x);
        top = std::min(top, y), bottom = std::max(bottom, y);
      }
  // The framing fits the bounds' sphere in the 45° view: the mesh fills a good part of the height,
  // around the middle, and is not cut by the edges.
  EXPECT_GT(lit, 64 * 48 / 8) << lit << " pixels lit";  // about a fifth
  EXPECT_GT(left, 0);
  EXPECT_LT(right, 63);
  EXPECT_GT(top, 0);
  EXPECT_LT(bottom, 47);
  EXPECT_NEAR((left + right) / 2.0, 31.5, 3.0);
  EXPECT_NEAR((top + bottom) / 2.0, 23.5, 3.0);
  EXPECT_GT(image.at(32, 24).x, 0.0f);
}

TEST_F(Cli, AFileKindRtDoesNotReadNamesTheKindsItReads) {
  const fs::path ply = write("bunny.ply", "ply\nformat ascii 1.0\nend_header\n");
  const Result r = run("render " + ply.string() + " -q -o " + (dir_ / "x.png").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "rt: " + ply.string() +
                       ": rt does not read .ply files; it reads JSON scenes (.json, or no "
                       "extension), glTF 2.0 (.gltf, .glb) and Wavefront OBJ (.obj); convert the "
                       "model to glTF or OBJ\n");
}

// A JSON scene that nothing lights renders as before, with a warning saying how to light it.
TEST_F(Cli, ASceneWithoutLightRendersWithAWarning) {
  const auto render = [&](const fs::path& scene, const std::string& options = "") {
    const Result r = run("render " + scene.string() + " -q --width 16 --height 12 -o " +
                         (dir_ / "x.exr").string() + " " + options);
    EXPECT_EQ(r.status, 0) << r.err;
    return r.err;
  };
  const fs::path dark = write("dark.json", R"({"render": {"ambient": [0.2, 0.2, 0.2]},
      "objects": [{"type": "sphere"}]})");
  EXPECT_EQ(render(dark), "rt: warning: " + dark.string() +
                              ": no light: the scene has no \"lights\" entry and no object with an "
                              "emissive material, so only the ambient term and the background "
                              "show; add a \"lights\" entry such as {\"type\": \"point\", "
                              "\"position\": [0, 0, 5]} (a light at the camera)\n");
  EXPECT_GT(rt::readExr(dir_ / "x.exr").at(8, 6).x, 0.0f);  // the ambient term still shows
  EXPECT_EQ(render(dark, "--eye-light"), "");               // it needs no light
  EXPECT_EQ(render(fs::path(RT_SOURCE_DIR) / "scenes" / "whitted.json"), "");
  const fs::path lamp = write("lamp.json", R"({"materials": {"lamp": {"emission": [1, 1, 1]}},
      "objects": [{"type": "sphere", "material": "lamp"}]})");
  EXPECT_EQ(render(lamp), "");
}

TEST_F(Cli, UnsupportedOutputExtensionExitsTwoBeforeRendering) {
  const fs::path scene = write("small.json", kSmallScene);
  const Result r = run("render " + scene.string() + " -o " + (dir_ / "x.jpg").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("x.jpg"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "x.jpg"));
}

// Every kind of bad scene reaches the user as exit status 2 with the place named.
struct BadScene {
  const char* name;
  const char* json;
  const char* expected;  // a part of the message
  friend void PrintTo(const BadScene& c, std::ostream* os) { *os << c.name; }
};

class BadScenes : public Cli, public ::testing::WithParamInterface<BadScene> {};

TEST_P(BadScenes, ExitTwoNamingThePlace) {
  const BadScene& c = GetParam();
  const fs::path scene = write("scene.json", c.json);
  const fs::path png = dir_ / "never.png";
  const Result r = run("render " + scene.string() + " --quiet -o " + png.string());
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find(c.expected), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("scene.json"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(png));
}

INSTANTIATE_TEST_SUITE_P(
    Cases, BadScenes,
    ::testing::Values(
        BadScene{"Syntax", R"({"image": {"width": 10,}})", "scene.json:1:"},
        BadScene{"NaN", R"({"render": {"min_weight": NaN}})", "scene.json:1:"},
        BadScene{"FloatRange", R"({"objects": [{"type": "sphere", "radius": 1e39}]})",
                 "/objects/0/radius"},
        BadScene{"Overflow", R"({"objects": [{"type": "sphere", "radius": 1e999}]})",
                 "/objects/0/radius"},
        BadScene{"DuplicateKey", R"({"image": {"width": 10, "width": 20}})", "/image/width"},
        BadScene{"WrongType", R"({"objects": [{"type": "sphere", "radius": "big"}]})",
                 "/objects/0/radius"},
        BadScene{"UnknownKey", R"({"objects": [{"type": "sphere", "raduis": 2}]})", "radius"},
        BadScene{"MissingMesh", R"({"objects": [{"type": "mesh", "file": "nope.obj"}]})",
                 "nope.obj"},
        BadScene{"Radius", R"({"objects": [{"type": "sphere", "radius": 0}]})",
                 "/objects/0/radius"},
        BadScene{"UpZero", R"({"camera": {"up": [0, 0, 0]}})", "/camera/up"},
        BadScene{"UpParallel", R"({"camera": {"up": [0, 0, 1]}})", "/camera/up"},
        BadScene{"FromIsTo", R"({"camera": {"from": [1, 2, 3], "to": [1, 2, 3]}})", "/camera"},
        BadScene{"ZeroNormal", R"({"objects": [{"type": "plane", "normal": [0, 0, 0]}]})",
                 "/objects/0/normal"},
        BadScene{"ZeroDirection",
                 R"({"lights": [{"type": "directional", "direction": [0, 0, 0]}]})",
                 "/lights/0/direction"},
        BadScene{"Fov", R"({"camera": {"fov_y": 180}})", "/camera/fov_y"},
        BadScene{"Ior", R"({"materials": {"g": {"ior": 0}}})", "/materials/g/ior"},
        BadScene{"AttenuationDistance", R"({"materials": {"g": {"attenuation_distance": 0}}})",
                 "/materials/g/attenuation_distance"},
        BadScene{"NegativeColour", R"({"materials": {"g": {"diffuse": [0.5, -0.1, 0]}}})",
                 "/materials/g/diffuse"},
        BadScene{"WidthZero", R"({"image": {"width": 0}})", "/image/width"},
        BadScene{"WidthHuge", R"({"image": {"width": 40000}})", "/image/width"},
        BadScene{"NegativeDepth", R"({"render": {"max_depth": -1}})", "/render/max_depth"},
        BadScene{"DepthBeyondLimit", R"({"render": {"max_depth": 100000}})", "/render/max_depth"},
        BadScene{"FarCoordinate", R"({"lights": [{"type": "point", "position": [0, 0, 1e20]}]})",
                 "/lights/0/position/2"},
        BadScene{"HugeRadius", R"({"objects": [{"type": "sphere", "radius": 1e19}]})",
                 "/objects/0/radius"},
        BadScene{"NegativeWeight", R"({"render": {"min_weight": -0.5}})", "/render/min_weight"},
        BadScene{"UnknownMaterial", R"({"objects": [{"type": "sphere", "material": "gold"}]})",
                 "/objects/0/material"},
        BadScene{
            "TriangleIndex",
            R"({"objects": [{"type": "triangles", "vertices": [[0,0,0],[1,0,0],[0,1,0]], "indices": [[0,1,3]]}]})",
            "/objects/0/indices"}),
    [](const ::testing::TestParamInfo<BadScene>& info) { return std::string(info.param.name); });

TEST_F(Cli, ObjFaceIndexOutOfRangeNamesShapeAndFace) {
  write("broken.obj", "o wing\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 9\n");
  const fs::path scene =
      write("scene.json", R"({"objects": [{"type": "mesh", "file": "broken.obj"}]})");
  const Result r = run("render " + scene.string() + " --quiet -o " + (dir_ / "x.png").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("broken.obj"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("\"wing\""), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("face 2"), std::string::npos) << r.err;
}

TEST_F(Cli, ObjIndexBeyondIntIsNotWrappedAround) {
  // atoi would turn 4294967299 into 3, a valid index.
  write("wrap.obj", "o t\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4294967299\n");
  const fs::path scene =
      write("scene.json", R"({"objects": [{"type": "mesh", "file": "wrap.obj"}]})");
  const Result r = run("render " + scene.string() + " --quiet -o " + (dir_ / "x.png").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("wrap.obj:5"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("4294967299"), std::string::npos) << r.err;
}

TEST_F(Cli, DeepNestingIsRejectedQuickly) {
  const fs::path scene = write("deep.json", std::string(200000, '['));
  const Result r = run("render " + scene.string() + " --quiet -o " + (dir_ / "x.png").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("nesting"), std::string::npos) << r.err.substr(0, 200);
  EXPECT_LT(r.err.size(), 300u);  // one short line, not a pointer per level
}

// SIGTERM while the image is being written: the handler removes the temporary file and the image
// already there stays as it was. The signal goes when inotify reports the temporary file, and the
// process is stopped first to see the write still in progress, so no timing decides the outcome.
TEST_F(Cli, AnInterruptedWriteLeavesNoTemporaryFile) {
  // Sky only: the render is quick, encoding 9 Mpixels to PNG takes far longer than stopping rt.
  const fs::path scene = write("sky.json", R"({"render": {"background": [0.3, 0.5, 0.7]}})");
  const fs::path png = dir_ / "big.png";
  std::ofstream(png) << "precious";
  const auto isTemporary = [](const std::string& name) {
    return name.rfind(".big.png.tmp", 0) == 0;
  };
  const int watch = ::inotify_init1(IN_NONBLOCK | IN_CLOEXEC);
  ASSERT_GE(watch, 0);
  ASSERT_GE(::inotify_add_watch(watch, dir_.c_str(), IN_CREATE), 0);
  const pid_t pid = spawnRt({"render", scene.string(), "--quiet", "--width", "3000", "--height",
                             "3000", "-o", png.string()});
  ASSERT_GT(pid, 0);
  bool created = false;
  int status = 0;
  // Until the temporary file appears (or rt exits without one, or 5 minutes pass: a hang).
  for (int idle = 0; !created && idle < 300;) {
    pollfd p{watch, POLLIN, 0};
    const int ready = ::poll(&p, 1, 1000);
    if (ready > 0) {
      alignas(inotify_event) char buffer[4096];
      const ssize_t n = ::read(watch, buffer, sizeof buffer);
      for (ssize_t at = 0; at < n;) {
        const auto* e = reinterpret_cast<const inotify_event*>(buffer + at);
        created |= e->len > 0 && isTemporary(e->name);
        at += ssize_t(sizeof(inotify_event) + e->len);
      }
    } else if (::waitpid(pid, &status, WNOHANG) == pid) {
      break;
    } else {
      ++idle;
    }
  }
  ::close(watch);
  if (!created && ::waitpid(pid, &status, WNOHANG) == 0)
    ::kill(pid, SIGKILL), ::waitpid(pid, &status, 0);
  ASSERT_TRUE(created) << "rt ended (status " << status << ") without writing a temporary file";
  ASSERT_EQ(::kill(pid, SIGSTOP), 0);
  ASSERT_EQ(::waitpid(pid, &status, WUNTRACED), pid);
  ASSERT_TRUE(WIFSTOPPED(status)) << "status " << status;
  bool inProgress = false;
  for (const auto& entry : fs::directory_iterator(dir_))
    inProgress |= isTemporary(entry.path().filename().string());
  ASSERT_TRUE(inProgress) << "the write finished before rt was stopped";
  ASSERT_EQ(slurp(png), "precious");
  ASSERT_EQ(::kill(pid, SIGTERM), 0);  // pending until the process runs again
  ASSERT_EQ(::kill(pid, SIGCONT), 0);
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  // The handler re-raises the signal once it has cleaned up: death by SIGTERM, not an exit.
  EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGTERM) << "status " << status;
  for (const auto& entry : fs::directory_iterator(dir_))
    EXPECT_FALSE(isTemporary(entry.path().filename().string())) << entry.path();
  EXPECT_EQ(slurp(png), "precious");
}

TEST_F(Cli, MissingSceneFileExitsTwo) {
  const Result r = run("render " + (dir_ / "absent.json").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("absent.json"), std::string::npos) << r.err;
}

// ---- every render option through the command path: each changes what it should ----

namespace {

// Pixels (any channel) that differ between two EXRs of one size.
size_t differingPixels(const rt::Framebuffer& a, const rt::Framebuffer& b) {
  size_t n = 0;
  for (size_t i = 0; i < a.pixels.size() && i < b.pixels.size(); ++i)
    n += a.pixels[i] != b.pixels[i];
  return n;
}

nlohmann::json statsOf(const fs::path& file) { return nlohmann::json::parse(slurp(file)); }

}  // namespace

TEST_F(Cli, ExposureScalesEveryLinearValueByAPowerOfTwo) {
  const fs::path scene = write("small.json", kSmallScene);
  for (const char* ev : {"0", "1", "-1"}) {
    const Result r = run("render " + scene.string() + " -q --exposure " + ev + " -o " +
                         (dir_ / (std::string("e") + ev + ".exr")).string());
    ASSERT_EQ(r.status, 0) << r.err;
  }
  const rt::Framebuffer base = rt::readExr(dir_ / "e0.exr"), up = rt::readExr(dir_ / "e1.exr"),
                        down = rt::readExr(dir_ / "e-1.exr");
  ASSERT_EQ(up.pixels.size(), base.pixels.size());
  // Every source (lights, emission, ambient, background) times 2: every term of the sum doubles,
  // and doubling is exact in binary, so the image is exactly twice (or half) the other.
  size_t lit = 0, wrong = 0;
  for (size_t i = 0; i < base.pixels.size(); ++i) {
    lit += base.pixels[i].x > 0.0f;
    wrong += up.pixels[i] != 2.0f * base.pixels[i] || down.pixels[i] != 0.5f * base.pixels[i];
  }
  EXPECT_GT(lit, base.pixels.size() / 2);
  EXPECT_EQ(wrong, 0u);
}

TEST_F(Cli, SppTracesThatManyCameraRaysPerPixel) {
  const fs::path scene = write("small.json", kSmallScene);
  for (int spp : {1, 4, 9}) {
    const fs::path stats = dir_ / ("spp" + std::to_string(spp) + ".json");
    const Result r =
        run("render " + scene.string() + " -q --width 20 --height 10 --spp " + std::to_string(spp) +
            " -o " + (dir_ / "s.png").string() + " --stats " + stats.string());
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_EQ(statsOf(stats)["rays"]["camera"].get<int>(), 200 * spp) << spp;
  }
}

TEST_F(Cli, AdaptiveAntialiasingSamplesThePixelCorners) {
  // A sky only: no corners differ, so adaptive traces the (8 + 1) × (6 + 1) corner lattice of the
  // one 16-pixel tile and splits nothing; stratified traces the 48 centres.
  const fs::path scene =
      write("sky.json",
            R"({"image": {"width": 8, "height": 6}, "render": {"background": [0.2, 0.4, 0.6]}})");
  const auto cameraRays = [&](const std::string& aa) {
    const fs::path stats = dir_ / (aa + ".json");
    const Result r = run("render " + scene.string() + " -q --aa " + aa + " -o " +
                         (dir_ / "a.png").string() + " --stats " + stats.string());
    EXPECT_EQ(r.status, 0) << r.err;
    return statsOf(stats)["rays"]["camera"].get<int>();
  };
  EXPECT_EQ(cameraRays("adaptive"), 9 * 7);
  EXPECT_EQ(cameraRays("stratified"), 8 * 6);
}

TEST_F(Cli, ExrHalfWritesHalfChannels) {
  const fs::path scene = write("small.json", kSmallScene);
  for (const bool half : {false, true}) {
    const fs::path exr = dir_ / (half ? "half.exr" : "float.exr");
    const Result r =
        run("render " + scene.string() + " -q -o " + exr.string() + (half ? " --exr-half" : ""));
    ASSERT_EQ(r.status, 0) << r.err;
    Imf::InputFile file(exr.c_str());
    for (const char* name : {"R", "G", "B"}) {
      const Imf::Channel* channel = file.header().channels().findChannel(name);
      ASSERT_NE(channel, nullptr) << name;
      EXPECT_EQ(channel->type, half ? Imf::HALF : Imf::FLOAT) << name;
    }
  }
}

// A sphere and an open cylinder 2e4 radii away, filling a narrow view: the textbook quadratic
// loses hits there (stability case S5, S6), the cancellation-free one agrees with the naive
// backend in double.
TEST_F(Cli, SphereAndCylinderTestsChooseTheQuadratic) {
  const fs::path scene = write("far.json", R"({"image": {"width": 64, "height": 64},
      "camera": {"from": [0, 0, 0], "to": [0, 0, -1], "fov_y": 0.0115},
      "render": {"background": [1, 0, 0]},
      "materials": {"glow": {"diffuse": [0, 0, 0], "emission": [0, 1, 0]}},
      "objects": [{"type": "sphere", "center": [0.3, 0.2, -20000], "radius": 1, "material": "glow"},
                  {"type": "cylinder", "base": [-0.2, -1.5, -20000], "top": [-0.2, 1.5, -20000], "radius": 0.2,
                   "caps": false, "material": "glow"}]})");
  const auto render = [&](const std::string& options) {
    const fs::path exr = dir_ / "far.exr";
    const Result r = run("render " + scene.string() + " -q -o " + exr.string() + " " + options);
    EXPECT_EQ(r.status, 0) << options << ": " << r.err;
    return rt::readExr(exr);
  };
  const rt::Framebuffer reference = render("--backend naive --precision double");
  size_t hit = 0;
  for (const rt::Color& c : reference.pixels) hit += c.y > 0.5f;
  EXPECT_GT(hit, 64u * 64u / 8);  // the shapes fill a good part of the view (923 of 4096 pixels)
  EXPECT_EQ(differingPixels(render(""), reference), 0u);
  EXPECT_EQ(differingPixels(render("--sphere-test stable --cylinder-test stable"), reference), 0u);
  EXPECT_GT(differingPixels(render("--sphere-test naive"), reference), 0u);
  EXPECT_GT(differingPixels(render("--cylinder-test naive"), reference), 0u);
}

// A floor point whose shadow ray meets a blocker 0.7 away: the error-bound offset keeps the
// shadow; an epsilon offset of 1.5 along the normal starts the ray past the blocker.
TEST_F(Cli, RayOffsetEpsilonMovesTheShadowRayByTheEpsilon) {
  const fs::path scene = write("blocked.json", R"({"image": {"width": 1, "height": 1},
      "lights": [{"type": "point", "position": [2, 0, 2]}],
      "objects": [{"type": "plane", "point": [0, 0, 0], "normal": [0, 0, 1]},
                  {"type": "sphere", "center": [0.5, 0, 0.5], "radius": 0.2}]})");
  const auto pixel = [&](const std::string& options) {
    const fs::path exr = dir_ / "b.exr";
    const Result r = run("render " + scene.string() + " -q -o " + exr.string() + " " + options);
    EXPECT_EQ(r.status, 0) << options << ": " << r.err;
    return rt::readExr(exr).at(0, 0).x;
  };
  EXPECT_EQ(pixel(""), 0.0f);
  // ε = 1e-4: still short of the blocker
  EXPECT_EQ(pixel("--ray-offset epsilon"), 0.0f);
  // ε is read only with --ray-offset epsilon
  EXPECT_EQ(pixel("--ray-epsilon 1.5"), 0.0f);
  EXPECT_EQ(pixel("--ray-offset ulp256"), 0.0f);
  // Lit: k_d·N·L at the floor point, L toward (2, 0, 2) at 45°, no attenuation (a = 1).
  const double lit = 0.8 * std::sqrt(0.5);
  EXPECT_NEAR(pixel("--ray-offset epsilon --ray-epsilon 1.5"), lit, 1e-6);
}

namespace {

// Two triangles sharing the edge A–C, which lies in the plane of the camera's middle row (its
// `up` is the plane's normal), so that every ray of the 1-pixel-high image passes within rounding
// of the edge. Stored ABC + CDA: the layout in which Embree's default test leaks (stability
// case S1) and its robust test does not.
std::string sharedEdgeScene() {
  const glm::dvec3 n = glm::normalize(glm::dvec3(0.3, 0.9, 0.2));
  const glm::dvec3 f = glm::normalize(glm::cross(n, glm::dvec3(1, 0, 0.1)));
  const glm::dvec3 r = glm::normalize(glm::cross(f, n));
  const glm::dvec3 a = 2.5 * f + 0.009 * r, c = 3.4 * f - 0.011 * r, m = 0.5 * (a + c);
  const glm::dvec3 b = m + 0.6 * n + 0.3 * r, d = m - 0.5 * n - 0.2 * r;
  const auto v = [](const glm::dvec3& p) { return nlohmann::json::array({p.x, p.y, p.z}); };
  const nlohmann::json scene = {
      {"image", {{"width", 4000}, {"height", 1}}},
      // the edge fills the row
      {"camera", {{"from", {0, 0, 0}}, {"to", v(f)}, {"up", v(n)}, {"fov_y", 0.00013}}},
      {"render", {{"background", {1, 0, 0}}}},
      {"materials", {{"glow", {{"diffuse", {0, 0, 0}}, {"emission", {0, 1, 0}}}}}},
      {"objects",
       {{{"type", "triangles"},
         {"vertices", {v(a), v(b), v(c), v(d)}},
         {"indices", {{0, 1, 2}, {2, 3, 0}}},
         {"material", "glow"}}}}};
  return scene.dump();
}

}  // namespace

TEST_F(Cli, EmbreeRobustClosesTheSharedEdge) {
  const fs::path scene = write("edge.json", sharedEdgeScene());
  const auto render = [&](const std::string& options) {
    const fs::path exr = dir_ / "edge.exr";
    const Result r = run("render " + scene.string() + " -q -o " + exr.string() + " " + options);
    EXPECT_EQ(r.status, 0) << options << ": " << r.err;
    return rt::readExr(exr);
  };
  const rt::Framebuffer reference = render("--backend naive --precision double");
  size_t onEdge = 0;
  for (const rt::Color& c : reference.pixels) onEdge += c.y == 1.0f;
  EXPECT_GT(onEdge, 3000u);  // the edge spans most of the row, and the reference closes it
  const size_t leaks = differingPixels(render("--embree-fast"), reference);
  EXPECT_GT(leaks, 0u)
      << "the fast test closed the edge: this test no longer shows robust traversal's effect";
  EXPECT_EQ(differingPixels(render(""), reference), 0u);  // robust, the default
  EXPECT_EQ(differingPixels(render("--embree-robust"), reference), 0u);
  std::printf("shared edge: %zu of %zu pixels leak with --embree-fast, none by default\n", leaks,
              reference.pixels.size());
}

// The Cornell box's corner lines, where the packet and single-ray kernels pick different walls
// (as PixelRayTreeFollowsThePacketRender sees): --packets off changes those pixels and no others.
TEST_F(Cli, PacketsOffTracesOneRayAtATime) {
  const fs::path box =
      fs::path(RT_SOURCE_DIR) / "scenes/models/cornell-box/CornellBox-Original.glb";
  const auto render = [&](const std::string& options) {
    const fs::path exr = dir_ / "box.exr";
    const Result r = run("render " + box.string() + " -q --width 160 --height 160 -o " +
                         exr.string() + " " + options);
    EXPECT_EQ(r.status, 0) << options << ": " << r.err;
    return rt::readExr(exr);
  };
  const rt::Framebuffer packets = render("--packets on"), single = render("--packets off");
  const size_t differ = differingPixels(packets, single);
  EXPECT_GT(differ, 0u);                                // the flag reaches the intersector
  EXPECT_LT(differ, packets.pixels.size() / 100);       // ties on corner lines only
  EXPECT_EQ(differingPixels(render(""), packets), 0u);  // packets are the default
}

TEST_F(Cli, AFlagOfTheBackendNotChosenExitsTwoNamingBoth) {
  const fs::path scene = write("small.json", kSmallScene);
  const struct {
    const char* options;
    const char* flag;
  } cases[] = {{"--tri-test watertight", "--tri-test"},
               {"--precision double", "--precision"},
               {"--packets off --backend naive", "--packets"},
               {"--embree-quality low --backend naive", "--embree-quality"},
               {"--embree-robust --backend naive", "--embree-robust"},
               {"--embree-fast --backend naive", "--embree-fast"}};
  for (const auto& c : cases) {
    const Result r =
        run("render " + scene.string() + " -q -o " + (dir_ / "x.png").string() + " " + c.options);
    EXPECT_EQ(r.status, 2) << c.options;
    EXPECT_NE(r.err.find(c.flag), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("--backend naive"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("--backend embree"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir_ / "x.png")) << c.options;
  }
  // And each is accepted with its own backend.
  EXPECT_EQ(run("render " + scene.string() + " -q -o " + (dir_ / "n.png").string() +
                " --backend naive --tri-test watertight --precision double")
                .status,
            0);
  EXPECT_EQ(run("render " + scene.string() + " -q -o " + (dir_ / "e.png").string() +
                " --packets off --embree-quality low --embree-robust")
                .status,
            0);
  EXPECT_EQ(run("render " + scene.string() + " -q -o " + (dir_ / "f.png").string() +
                " --embree-quality high --embree-fast")
                .status,
            0);
  // Robust and fast at once is a contradiction, refused.
  const Result both = run("render " + scene.string() + " -q -o " + (dir_ / "b.png").string() +
                          " --embree-fast --embree-robust");
  EXPECT_EQ(both.status, 2) << both.err;
  EXPECT_FALSE(fs::exists(dir_ / "b.png"));
}

TEST_F(Cli, RenderHelpNamesEveryEnumeratedValue) {
  const Result r = run("render --help");
  ASSERT_EQ(r.status, 0);
  for (const char* values :
       {"stratified|adaptive", "inside-outside|barycentric|", "error-bound|epsilon|ulp256",
        "embree|naive", "low|medium|high", "stable|naive", "float|double", "on|off"})
    EXPECT_NE(r.out.find(values), std::string::npos) << values << " in:\n" << r.out;
}

TEST_F(Cli, StabilityWritesItsCsvToTheCurrentFolderByDefault) {
  const std::string command = "cd " + dir_.string() + " && " + RT_BINARY +
                              " stability --quick --case S9 >" + (dir_ / "out.txt").string() +
                              " 2>&1";
  ASSERT_EQ(std::system(command.c_str()), 0) << slurp(dir_ / "out.txt");
  const std::string csv = slurp(dir_ / "stability.csv");
  EXPECT_EQ(csv.rfind("case,method,parameter,failures,trials,", 0), 0u) << csv.substr(0, 200);
  EXPECT_NE(csv.find("\nS9,"), std::string::npos);
  EXPECT_EQ(csv.find("\nS1,"), std::string::npos);  // --case S9: that case alone
  const Result bad = run("stability --quick --case S99 --out " + dir_.string());
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.err.find("S99"), std::string::npos) << bad.err;
}

namespace {

// rt run on a pseudo-terminal (its stdin, stdout and stderr): what the terminal showed, and the
// status.
std::pair<std::string, int> runOnTerminal(const std::vector<std::string>& args) {
  std::vector<std::string> all = {RT_BINARY};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  int master = -1;
  const pid_t pid = ::forkpty(&master, nullptr, nullptr, nullptr);
  if (pid == 0) {
    ::execv(RT_BINARY, argv.data());
    ::_exit(127);
  }
  std::string shown;
  if (pid < 0) return {shown, -1};
  char buffer[4096];
  for (;;) {  // until the child closes the terminal (EIO once it has exited)
    const ssize_t n = ::read(master, buffer, sizeof buffer);
    if (n <= 0) break;
    shown.append(buffer, size_t(n));
  }
  ::close(master);
  int status = 0;
  ::waitpid(pid, &status, 0);
  return {shown, WIFEXITED(status) ? WEXITSTATUS(status) : -1};
}

}  // namespace

TEST_F(Cli, ProgressBarIsDrawnOnATerminalUnlessQuiet) {
  const fs::path scene = write("small.json", kSmallScene);
  const auto [shown, status] =
      runOnTerminal({"render", scene.string(), "-o", (dir_ / "p.png").string()});
  ASSERT_EQ(status, 0) << shown;
  EXPECT_NE(shown.find("[####"), std::string::npos) << shown;
  EXPECT_NE(shown.find("100%"), std::string::npos) << shown;
  const auto [quiet, quietStatus] =
      runOnTerminal({"render", scene.string(), "--quiet", "-o", (dir_ / "q.png").string()});
  ASSERT_EQ(quietStatus, 0) << quiet;
  EXPECT_EQ(quiet.find("[#"), std::string::npos) << quiet;
  EXPECT_EQ(quiet.find("100%"), std::string::npos) << quiet;
  EXPECT_NE(quiet.find("48x36"), std::string::npos) << quiet;  // the stats line stays
  // Not a terminal: no bar, even without --quiet (run() sends stderr to a file).
  const Result piped = run("render " + scene.string() + " -o " + (dir_ / "r.png").string());
  ASSERT_EQ(piped.status, 0) << piped.err;
  EXPECT_EQ(piped.err.find("100%"), std::string::npos) << piped.err;
}

// ---- glTF: --scene and --camera ----

TEST_F(Cli, GltfSceneAndCameraAreChosenByIndexAndName) {
  rt::test::Builder b = rt::test::twoScenesTwoCameras();
  const fs::path file = b.write("two_scenes");
  const fs::path gltf = dir_ / "two.gltf";
  fs::rename(file, gltf);
  // The camera by its ray tree's origin, the scene by its triangle count.
  const auto origin = [&](const std::string& options) {
    const Result r =
        run("render " + gltf.string() + " --width 1 --height 1 --pixel 0,0 " + options);
    EXPECT_EQ(r.status, 0) << options << ": " << r.err;
    const size_t at = r.out.find("camera depth 0 o (");
    return at == std::string::npos ? std::string("(none)")
                                   : r.out.substr(at + 17, r.out.find(')', at) - at - 16);
  };
  const auto triangles = [&](const std::string& options) {
    const fs::path stats = dir_ / "t.json";
    const Result r = run("render " + gltf.string() + " -q --width 4 --height 4 -o " +
                         (dir_ / "t.png").string() + " --stats " + stats.string() + " " + options);
    EXPECT_EQ(r.status, 0) << options << ": " << r.err;
    return r.status == 0 ? statsOf(stats)["primitives"]["triangles"].get<int>() : -1;
  };
  EXPECT_EQ(origin(""), "(0, 0, 5)");  // the default: the first camera the scene places
  EXPECT_EQ(origin("--camera side"), "(5, 0, 0)");
  EXPECT_EQ(origin("--camera 1"), "(5, 0, 0)");
  EXPECT_EQ(origin("--camera front"), "(0, 0, 5)");
  EXPECT_EQ(origin("--scene 1"), "(5, 0, 0)");  // the only camera scene 1 places
  EXPECT_EQ(triangles(""), 1);
  EXPECT_EQ(triangles("--scene 0"), 1);
  EXPECT_EQ(triangles("--scene 1"), 2);
  EXPECT_EQ(triangles("--scene 1 --camera side"), 2);

  const auto error = [&](const std::string& options) {
    const Result r =
        run("render " + gltf.string() + " -q -o " + (dir_ / "never.png").string() + " " + options);
    EXPECT_EQ(r.status, 2) << options;
    EXPECT_FALSE(fs::exists(dir_ / "never.png")) << options;
    return r.err;
  };
  EXPECT_NE(error("--scene 2").find("scene 2 does not exist (2 scenes)"), std::string::npos);
  EXPECT_NE(error("--camera top").find("no camera named or numbered \"top\" (2 cameras)"),
            std::string::npos);
  EXPECT_NE(error("--camera 2").find("no camera named or numbered \"2\""), std::string::npos);
  EXPECT_NE(
      error("--scene 1 --camera front").find("cameras[0]: no node of the scene places this camera"),
      std::string::npos);
  EXPECT_NE(error("--scene -1").find("--scene"), std::string::npos);
  // And for a JSON scene, which has neither.
  const fs::path json = write("small.json", kSmallScene);
  const Result r =
      run("render " + json.string() + " -q -o " + (dir_ / "never.png").string() + " --camera 0");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--scene and --camera apply to .gltf and .glb files only"),
            std::string::npos)
      << r.err;
}

// ---- --eye-light, warnings, failures after loading ----

// A floor point seen head on (the default camera at (0, 0, 5)), its one light behind an opaque
// sphere: the Whitted render is black there (no ambient); --eye-light shades it k_d·|N·D| = k_d
// (the ray is exactly −z) and traces no shadow ray.
TEST_F(Cli, EyeLightShadesCameraHitsAsByALightAtTheEye) {
  const fs::path scene = write("eye.json", R"({"image": {"width": 1, "height": 1},
      "materials": {"matte": {"diffuse": [0.25, 0.5, 0.75]}},
      "lights": [{"type": "point", "position": [3, 0, 3]}],
      "objects": [{"type": "plane", "point": [0, 0, 0], "normal": [0, 0, 1], "material": "matte"},
                  {"type": "sphere", "center": [1.5, 0, 1.5], "radius": 0.5}]})");
  const auto render = [&](const std::string& options) {
    const fs::path exr = dir_ / "eye.exr", stats = dir_ / "eye_stats.json";
    const Result r = run("render " + scene.string() + " -q -o " + exr.string() + " --stats " +
                         stats.string() + " " + options);
    EXPECT_EQ(r.status, 0) << options << ": " << r.err;
    return std::make_pair(rt::readExr(exr).at(0, 0), statsOf(stats));
  };
  const auto [whitted, whittedStats] = render("");
  EXPECT_EQ(whitted, rt::Color(0.0f));
  EXPECT_EQ(whittedStats["rays"]["shadow"].get<int>(), 1);
  const auto [eye, eyeStats] = render("--eye-light");
  EXPECT_EQ(eye, rt::Color(0.25f, 0.5f, 0.75f));
  EXPECT_EQ(eyeStats["rays"]["camera"].get<int>(), 1);
  EXPECT_EQ(eyeStats["rays"]["shadow"].get<int>(), 0);
}

// The same warning from two objects (one OBJ file placed twice) prints once, with its count.
TEST_F(Cli, RepeatedWarningsPrintOnceWithTheirCount) {
  write("strip.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2\n");
  const fs::path scene =
      write("twice.json", R"({"lights": [{"type": "point", "position": [0, 0, 5]}],
      "objects": [{"type": "mesh", "file": "strip.obj"},
      {"type": "mesh", "file": "strip.obj", "transform": [{"translate": [2, 0, 0]}]}]})");
  const Result r =
      run("render " + scene.string() + " -q --width 8 --height 6 -o " + (dir_ / "w.png").string());
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string warning = "rt: warning: " + (dir_ / "strip.obj").string() +
                              ": skipped 1 faces with fewer than 3 vertices (2 times)\n";
  EXPECT_NE(r.err.find(warning), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;  // that line alone
}

// A failure that is not the input's (here: the stats file cannot be written, its device being
// full) exits 1 with the reason, after the image was written.
TEST_F(Cli, AFailureAfterRenderingExitsOne) {
  const fs::path scene = write("small.json", kSmallScene);
  const fs::path png = dir_ / "done.png";
  const Result r =
      run("render " + scene.string() + " -q -o " + png.string() + " --stats /dev/full");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("rt: error: cannot write /dev/full: No space left on device"),
            std::string::npos)
      << r.err;
  EXPECT_TRUE(fs::exists(png));
}

TEST_F(Cli, CompareWithAReferenceOfAnotherSizeExitsTwo) {
  const fs::path scene = write("small.json", kSmallScene);
  const fs::path reference = dir_ / "ref.exr";
  ASSERT_EQ(
      run("render " + scene.string() + " -q --width 8 --height 4 -o " + reference.string()).status,
      0);
  const Result r = run("render " + scene.string() + " -q -o " + (dir_ / "x.png").string() +
                       " --compare " + reference.string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find(reference.string() + ": the reference is 8x4, the render 48x36"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "x.png"));
}
