// The rt binary as a user runs it: exit codes, messages, outputs, determinism across threads.
#include <fcntl.h>
#include <poll.h>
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

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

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
    std::replace(name.begin(), name.end(), '/', '_');  // a parameterised test's name: one folder, not two
    dir_ = fs::temp_directory_path() / ("rt_cli_" + std::to_string(::getpid()) + "_" + name);
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  Result run(const std::string& args) {
    const fs::path outFile = dir_ / "stdout.txt", errFile = dir_ / "stderr.txt";
    const std::string command = std::string(RT_BINARY) + " " + args + " >" + outFile.string() + " 2>" + errFile.string();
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
  for (const char* bad : {"--no-such-flag", "--width 0", "--width 40000", "--height -3", "--max-depth -1",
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
  const Result r = run("render " + scene.string() + " --backend naive --tri-test moller-trumbore --precision double -o " +
                       (dir_ / "n.png").string() + " --stats " + stats.string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("ray-primitive tests"), std::string::npos) << r.out;
  const auto j = nlohmann::json::parse(slurp(stats));
  EXPECT_EQ(j["backend"], "naive");
  EXPECT_GE(j["primitive_tests"].get<uint64_t>(), uint64_t(48 * 36 * 3));  // every camera ray × 3 primitives
}

TEST_F(Cli, RendersAndReportsStats) {
  const fs::path scene = write("small.json", kSmallScene);
  const fs::path png = dir_ / "a.png", exr = dir_ / "a.exr", stats = dir_ / "stats.json";
  const Result r = run("render " + scene.string() + " -o " + png.string() + " -o " + exr.string() + " --stats " +
                    stats.string());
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
    return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  };
  const double tick = 1.0 / double(sysconf(_SC_CLK_TCK));
  const double before = wall();
  const pid_t pid = spawnRt({"render", scene.string(), "-q", "-o", (dir_ / "s.png").string(), "--stats", stats.string()});
  ASSERT_GT(pid, 0);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  const double after = wall();
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "status " << status;
  const auto s = nlohmann::json::parse(slurp(stats))["startup"];
  const double command = s["command"], loaded = s["scene_loaded"], built = s["bvh_built"], tile = s["first_tile"],
               written = s["images_written"], tileUnix = s["first_tile_unix"];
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
  const std::string command = "cd " + dir_.string() + " && " + RT_BINARY + " render named.json --quiet >" +
                              (dir_ / "out.txt").string() + " 2>&1";
  ASSERT_EQ(std::system(command.c_str()), 0) << slurp(dir_ / "out.txt");
  EXPECT_TRUE(fs::exists(dir_ / "out" / "named.png"));
  EXPECT_NE(slurp(dir_ / "out.txt").find("48x36"), std::string::npos);  // --quiet keeps the stats line
}

TEST_F(Cli, OneAndTwoThreadsWriteIdenticalFiles) {
  const fs::path scene = write("small.json", kSmallScene);
  for (int threads : {1, 2}) {
    const std::string t = std::to_string(threads);
    const Result r = run("render " + scene.string() + " --quiet --threads " + t + " -o " + (dir_ / (t + ".png")).string() +
                      " -o " + (dir_ / (t + ".exr")).string());
    ASSERT_EQ(r.status, 0) << r.err;
  }
  EXPECT_EQ(slurp(dir_ / "1.png"), slurp(dir_ / "2.png"));
  EXPECT_EQ(slurp(dir_ / "1.exr"), slurp(dir_ / "2.exr"));
}

TEST_F(Cli, OverridesChangeTheRender) {
  const fs::path scene = write("small.json", kSmallScene);
  const fs::path stats = dir_ / "s.json";
  const Result r = run("render " + scene.string() + " --quiet --width 20 --height 10 --max-depth 0 -o " +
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
        BadScene{"FloatRange", R"({"objects": [{"type": "sphere", "radius": 1e39}]})", "/objects/0/radius"},
        BadScene{"Overflow", R"({"objects": [{"type": "sphere", "radius": 1e999}]})", "/objects/0/radius"},
        BadScene{"DuplicateKey", R"({"image": {"width": 10, "width": 20}})", "/image/width"},
        BadScene{"WrongType", R"({"objects": [{"type": "sphere", "radius": "big"}]})", "/objects/0/radius"},
        BadScene{"UnknownKey", R"({"objects": [{"type": "sphere", "raduis": 2}]})", "radius"},
        BadScene{"MissingMesh", R"({"objects": [{"type": "mesh", "file": "nope.obj"}]})", "nope.obj"},
        BadScene{"Radius", R"({"objects": [{"type": "sphere", "radius": 0}]})", "/objects/0/radius"},
        BadScene{"UpZero", R"({"camera": {"up": [0, 0, 0]}})", "/camera/up"},
        BadScene{"UpParallel", R"({"camera": {"up": [0, 0, 1]}})", "/camera/up"},
        BadScene{"FromIsTo", R"({"camera": {"from": [1, 2, 3], "to": [1, 2, 3]}})", "/camera"},
        BadScene{"ZeroNormal", R"({"objects": [{"type": "plane", "normal": [0, 0, 0]}]})", "/objects/0/normal"},
        BadScene{"ZeroDirection", R"({"lights": [{"type": "directional", "direction": [0, 0, 0]}]})",
                 "/lights/0/direction"},
        BadScene{"Fov", R"({"camera": {"fov_y": 180}})", "/camera/fov_y"},
        BadScene{"Ior", R"({"materials": {"g": {"ior": 0}}})", "/materials/g/ior"},
        BadScene{"NegativeColour", R"({"materials": {"g": {"diffuse": [0.5, -0.1, 0]}}})", "/materials/g/diffuse"},
        BadScene{"WidthZero", R"({"image": {"width": 0}})", "/image/width"},
        BadScene{"WidthHuge", R"({"image": {"width": 40000}})", "/image/width"},
        BadScene{"NegativeDepth", R"({"render": {"max_depth": -1}})", "/render/max_depth"},
        BadScene{"DepthBeyondLimit", R"({"render": {"max_depth": 100000}})", "/render/max_depth"},
        BadScene{"FarCoordinate", R"({"lights": [{"type": "point", "position": [0, 0, 1e20]}]})",
                 "/lights/0/position/2"},
        BadScene{"HugeRadius", R"({"objects": [{"type": "sphere", "radius": 1e19}]})", "/objects/0/radius"},
        BadScene{"NegativeWeight", R"({"render": {"min_weight": -0.5}})", "/render/min_weight"},
        BadScene{"UnknownMaterial", R"({"objects": [{"type": "sphere", "material": "gold"}]})",
                 "/objects/0/material"},
        BadScene{"TriangleIndex", R"({"objects": [{"type": "triangles", "vertices": [[0,0,0],[1,0,0],[0,1,0]], "indices": [[0,1,3]]}]})",
                 "/objects/0/indices"}),
    [](const ::testing::TestParamInfo<BadScene>& info) { return std::string(info.param.name); });

TEST_F(Cli, ObjFaceIndexOutOfRangeNamesShapeAndFace) {
  write("broken.obj", "o wing\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 9\n");
  const fs::path scene = write("scene.json", R"({"objects": [{"type": "mesh", "file": "broken.obj"}]})");
  const Result r = run("render " + scene.string() + " --quiet -o " + (dir_ / "x.png").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("broken.obj"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("\"wing\""), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("face 2"), std::string::npos) << r.err;
}

TEST_F(Cli, ObjIndexBeyondIntIsNotWrappedAround) {
  // atoi would turn 4294967299 into 3, a valid index.
  write("wrap.obj", "o t\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4294967299\n");
  const fs::path scene = write("scene.json", R"({"objects": [{"type": "mesh", "file": "wrap.obj"}]})");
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
  const auto isTemporary = [](const std::string& name) { return name.rfind(".big.png.tmp", 0) == 0; };
  const int watch = ::inotify_init1(IN_NONBLOCK | IN_CLOEXEC);
  ASSERT_GE(watch, 0);
  ASSERT_GE(::inotify_add_watch(watch, dir_.c_str(), IN_CREATE), 0);
  const pid_t pid = spawnRt({"render", scene.string(), "--quiet", "--width", "3000", "--height", "3000", "-o", png.string()});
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
  if (!created && ::waitpid(pid, &status, WNOHANG) == 0) ::kill(pid, SIGKILL), ::waitpid(pid, &status, 0);
  ASSERT_TRUE(created) << "rt ended (status " << status << ") without writing a temporary file";
  ASSERT_EQ(::kill(pid, SIGSTOP), 0);
  ASSERT_EQ(::waitpid(pid, &status, WUNTRACED), pid);
  ASSERT_TRUE(WIFSTOPPED(status)) << "status " << status;
  bool inProgress = false;
  for (const auto& entry : fs::directory_iterator(dir_)) inProgress |= isTemporary(entry.path().filename().string());
  ASSERT_TRUE(inProgress) << "the write finished before rt was stopped";
  ASSERT_EQ(slurp(png), "precious");
  ASSERT_EQ(::kill(pid, SIGTERM), 0);  // pending until the process runs again
  ASSERT_EQ(::kill(pid, SIGCONT), 0);
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  // The handler re-raises the signal once it has cleaned up: death by SIGTERM, not an exit.
  EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGTERM) << "status " << status;
  for (const auto& entry : fs::directory_iterator(dir_)) EXPECT_FALSE(isTemporary(entry.path().filename().string())) << entry.path();
  EXPECT_EQ(slurp(png), "precious");
}

TEST_F(Cli, MissingSceneFileExitsTwo) {
  const Result r = run("render " + (dir_ / "absent.json").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("absent.json"), std::string::npos) << r.err;
}
