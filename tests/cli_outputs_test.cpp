// The rt binary's outputs in a hostile environment: --stats on a full device, outputs that would
// replace the render's inputs, a planted default folder, a file-size limit, too little memory,
// and control characters in file names.
#include <fcntl.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "temp_dir.h"

namespace fs = std::filesystem;

namespace {

struct Result {
  int status = -1;  // the exit status, or -1 when killed by a signal
  int signal = 0;
  std::string out, err;
};

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

struct Limit {
  int resource;
  rlim_t bytes;
};

class CliOutputs : public ::testing::Test {
 protected:
  // rt with `args`, from the folder `cwd` (default: the test's), under `limits`.
  Result run(std::vector<std::string> args, std::vector<Limit> limits = {},
             std::optional<fs::path> cwd = std::nullopt) {
    const fs::path outFile = dir_ / ".stdout", errFile = dir_ / ".stderr";
    args.insert(args.begin(), RT_BINARY);
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    const std::string where = (cwd ? *cwd : dir_).string();
    const pid_t pid = ::fork();
    if (pid == 0) {
      const int out = ::open(outFile.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      const int err = ::open(errFile.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      ::dup2(out, STDOUT_FILENO);
      ::dup2(err, STDERR_FILENO);
      if (::chdir(where.c_str()) != 0) ::_exit(125);
      for (const Limit& l : limits) {
        rlimit r{l.bytes, l.bytes};
        if (::setrlimit(l.resource, &r) != 0) ::_exit(126);
      }
      ::execv(RT_BINARY, argv.data());
      ::_exit(127);
    }
    int raw = 0;
    ::waitpid(pid, &raw, 0);
    Result r;
    if (WIFEXITED(raw)) r.status = WEXITSTATUS(raw);
    if (WIFSIGNALED(raw)) r.signal = WTERMSIG(raw);
    r.out = slurp(outFile);
    r.err = slurp(errFile);
    fs::remove(outFile);
    fs::remove(errFile);
    return r;
  }

  fs::path write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name, std::ios::binary) << text;
    return dir_ / name;
  }

  std::vector<std::string> temporaries() const {
    std::vector<std::string> found;
    for (const auto& e : fs::recursive_directory_iterator(dir_))
      if (e.path().filename().string().find(".tmp-") != std::string::npos)
        found.push_back(e.path().string());
    return found;
  }

  const rt::test::TempDir tmp_{"rt_cli_outputs"};
  const fs::path dir_ = tmp_.path();
};

const char* kScene = R"({"image": {"width": 16, "height": 12},
  "lights": [{"type": "point", "position": [0, 2, 5]}],
  "objects": [{"type": "sphere"}]})";

// A triangle in OBJ, and a glTF that draws it from an external buffer (36 bytes: 3 float vec3).
const char* kTriangleObj = "v -1 -1 0\nv 1 -1 0\nv 0 1 0\nf 1 2 3\n";

std::string triangleGltf(const std::string& bufferUri) {
  return R"({"asset": {"version": "2.0"},
  "buffers": [{"uri": ")" +
         bufferUri + R"(", "byteLength": 36}],
  "bufferViews": [{"buffer": 0, "byteLength": 36}],
  "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                 "min": [-1, -1, 0], "max": [1, 1, 0]}],
  "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
  "nodes": [{"mesh": 0}], "scenes": [{"nodes": [0]}], "scene": 0})";
}

void writeTriangleBuffer(const fs::path& p) {
  const float v[9] = {-1, -1, 0, 1, -1, 0, 0, 1, 0};
  std::ofstream(p, std::ios::binary).write(reinterpret_cast<const char*>(v), sizeof v);
}

bool hasRawControl(const std::string& s) {
  return std::any_of(s.begin(), s.end(), [](char c) {
    const auto u = static_cast<unsigned char>(c);
    return (u < 0x20 && u != '\n') || u == 0x7F;
  });
}

}  // namespace

// --stats /dev/full exited 0: the write failing is an error (exit 1) naming the device; the
// image is written and /dev/full stays a device.
TEST_F(CliOutputs, StatsToAFullDeviceExitsOne) {
  write("s.json", kScene);
  const Result r = run({"render", "s.json", "-q", "-o", "s.png", "--stats", "/dev/full"});
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("rt: error: cannot write /dev/full: No space left on device"),
            std::string::npos)
      << r.err;
  EXPECT_TRUE(fs::is_regular_file(dir_ / "s.png"));
  EXPECT_TRUE(fs::is_character_file("/dev/full"));
  const Result null = run({"render", "s.json", "-q", "-o", "s.png", "--stats", "/dev/null"});
  EXPECT_EQ(null.status, 0) << null.err;
}

// --stats truncated in place and followed symlinks: now a new file replaces the name, so a link's
// target, another hard link and a file's mode survive.
TEST_F(CliOutputs, StatsReplacesItsFileAtomicallyKeepingTheMode) {
  write("s.json", kScene);
  write("kept.txt", "not stats");
  fs::create_symlink("kept.txt", dir_ / "link.json");
  write("private.json", "old");
  ASSERT_EQ(::chmod((dir_ / "private.json").c_str(), 0600), 0);
  for (const char* target : {"link.json", "private.json"}) {
    const Result r = run({"render", "s.json", "-q", "-o", "s.png", "--stats", target});
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(slurp(dir_ / target).find("\"width\": 16"), std::string::npos) << target;
  }
  EXPECT_EQ(slurp(dir_ / "kept.txt"), "not stats");
  EXPECT_FALSE(fs::is_symlink(dir_ / "link.json"));
  struct stat st {};
  ASSERT_EQ(::stat((dir_ / "private.json").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  EXPECT_TRUE(temporaries().empty());
}

// `-o <texture>` and `--stats <model>` overwrote the render's own inputs: refused (exit 2) before
// rendering, under any name (a hard link too), the inputs unchanged.
TEST_F(CliOutputs, AnOutputThatIsAnInputIsRefused) {
  write("s.json", R"({"lights": [{"type": "point", "position": [0, 2, 5]}],
    "objects": [{"type": "mesh", "file": "tri.obj"}]})");
  write("tri.obj", kTriangleObj);
  writeTriangleBuffer(dir_ / "tri.bin");
  write("tri.gltf", triangleGltf("tri.bin"));
  fs::create_hard_link(dir_ / "tri.obj", dir_ / "alias.exr");
  fs::create_hard_link(dir_ / "tri.bin", dir_ / "bin.png");
  struct Case {
    std::vector<std::string> args;
    const char* refused;
  };
  for (const Case& c : {Case{{"s.json", "--stats", "tri.obj"}, "tri.obj: the --stats file"},
                        Case{{"s.json", "--stats", "s.json"}, "s.json: the --stats file"},
                        Case{{"s.json", "-o", "alias.exr"}, "alias.exr: the image"},
                        Case{{"tri.gltf", "-o", "bin.png"}, "bin.png: the image"},
                        Case{{"tri.gltf", "--stats", "tri.gltf"}, "tri.gltf: the --stats file"}}) {
    std::vector<std::string> args = {"render", "-q", "--width", "8", "--height", "6"};
    args.insert(args.end(), c.args.begin(), c.args.end());
    const Result r = run(args);
    EXPECT_EQ(r.status, 2) << c.refused << ": " << r.err;
    EXPECT_NE(r.err.find(std::string(c.refused) + " would replace a file this render reads"),
              std::string::npos)
        << r.err;
    EXPECT_EQ(r.out, "") << "rendered before refusing: " << c.refused;
  }
  EXPECT_EQ(slurp(dir_ / "tri.obj"), kTriangleObj);
  EXPECT_EQ(fs::file_size(dir_ / "tri.bin"), 36u);
  EXPECT_NE(slurp(dir_ / "s.json").find("tri.obj"), std::string::npos);
  EXPECT_NE(slurp(dir_ / "tri.gltf").find("tri.bin"), std::string::npos);
  // The same file named twice as outputs: refused too.
  const Result twice = run({"render", "s.json", "-q", "-o", "x.png", "--stats", "./x.png"});
  EXPECT_EQ(twice.status, 2) << twice.err;
}

// With no -o, a planted `out -> elsewhere` sent the image into its target.
TEST_F(CliOutputs, ASymlinkedDefaultFolderIsRefused) {
  write("s.json", kScene);
  fs::create_directory(dir_ / "elsewhere");
  fs::create_directory_symlink("elsewhere", dir_ / "out");
  const Result r = run({"render", "s.json", "-q"});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("out: the default output folder is a symbolic link"), std::string::npos)
      << r.err;
  EXPECT_TRUE(fs::is_empty(dir_ / "elsewhere"));
  fs::remove(dir_ / "out");
  EXPECT_EQ(run({"render", "s.json", "-q"}).status, 0);
  EXPECT_TRUE(fs::is_regular_file(dir_ / "out" / "s.png"));
}

// Checked before the scene is loaded or rendered: a parent that is a file, a folder as the
// target, a name longer than NAME_MAX (and a 255-byte name works).
TEST_F(CliOutputs, UnwritableOutputsAreRefusedBeforeRendering) {
  write("s.json", kScene);
  write("file", "x");
  fs::create_directory(dir_ / "folder.json");
  for (const std::vector<std::string>& bad : {std::vector<std::string>{"-o", "file/x.png"},
                                              {"--stats", "folder.json"},
                                              {"-o", std::string(252, 'n') + ".png"}}) {
    std::vector<std::string> args = {"render", "s.json", "-q"};
    args.insert(args.end(), bad.begin(), bad.end());
    const Result r = run(args);
    EXPECT_EQ(r.status, 2) << bad[1] << ": " << r.err;
    EXPECT_EQ(r.out, "") << bad[1];
  }
  const std::string longest = std::string(251, 'n') + ".png";
  EXPECT_EQ(run({"render", "s.json", "-q", "-o", longest}).status, 0);
  EXPECT_TRUE(fs::is_regular_file(dir_ / longest));
  EXPECT_TRUE(temporaries().empty());
}

// `ulimit -f 40` killed rt with SIGXFSZ and left a 40 KB temporary file: the write now fails with
// EFBIG, reported (exit 1), the temporary file removed and the old image kept.
TEST_F(CliOutputs, AFileSizeLimitIsAnErrorNotADeath) {
  write("noise.json", R"({"image": {"width": 800, "height": 600},
    "lights": [{"type": "point", "position": [0, 2, 5]}],
    "materials": {"c": {"checker": {"color": [0.9, 0.1, 0.3], "size": 0.003}}},
    "objects": [{"type": "sphere", "material": "c"}]})");
  write("img.png", "previous");
  const Result r =
      run({"render", "noise.json", "-q", "-o", "img.png"}, {{RLIMIT_FSIZE, 40 * 1024}});
  EXPECT_EQ(r.signal, 0) << "killed by signal " << r.signal;
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_NE(r.err.find("cannot write img.png: File too large"), std::string::npos) << r.err;
  EXPECT_TRUE(slurp(dir_ / "img.png") == "previous");
  EXPECT_TRUE(temporaries().empty());
  // The same image fits without the limit, and is larger than it (so the limit was reached).
  ASSERT_EQ(run({"render", "noise.json", "-q", "-o", "img.png"}).status, 0);
  EXPECT_GT(fs::file_size(dir_ / "img.png"), 40u * 1024u);
}

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define RT_SANITIZED 1
#else
#define RT_SANITIZED 0
#endif

// 32768 × 32768 needs a 12 GiB framebuffer and 3 GiB of PNG rows: with 1 GiB of address space
// this was a bare std::bad_alloc. Now it is refused before allocating, naming each buffer and the
// limit; and running out of memory anywhere else names the stage.
TEST_F(CliOutputs, TooLittleMemorySaysWhatAndHowMuch) {
  if (RT_SANITIZED) GTEST_SKIP() << "a sanitizer's shadow memory needs more than the cap";
  write("sky.json", R"({"render": {"background": [0.3, 0.5, 0.7]}})");
  const rlim_t oneGiB = rlim_t(1) << 30;
  const Result r = run({"render", "sky.json", "-q", "--width", "32768", "--height", "32768"},
                       {{RLIMIT_AS, oneGiB}});
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_NE(r.err.find("rt: error: the 32768x32768 image needs 12.0 GiB for its framebuffer and "
                       "3.0 GiB to encode the PNG (15.0 GiB), more than the"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("RLIMIT_AS (1.0 GiB)"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "out" / "sky.png"));

  // A scene file of 1.5 GiB (sparse: no disk) cannot be held in 1 GiB.
  const fs::path big = dir_ / "big.json";
  { std::ofstream(big) << "{"; }
  fs::resize_file(big, (rlim_t(3) << 29));
  const Result load = run({"render", "big.json", "-q"}, {{RLIMIT_AS, oneGiB}});
  EXPECT_EQ(load.status, 1) << load.err;
  EXPECT_NE(load.err.find("rt: error: out of memory while loading the scene (peak resident memory"),
            std::string::npos)
      << load.err;
}

// A mesh `file` and a glTF URI (after percent-decoding) holding ESC, BEL and CR were printed raw,
// which can retitle the terminal or overwrite the line: every byte is escaped.
TEST_F(CliOutputs, ControlCharactersFromFilesAreEscaped) {
  write("mesh.json",
        "{\"objects\": [{\"type\": \"mesh\", \"file\": "
        "\"a\\u001b]0;owned\\u0007\\rrender OK.obj\"}]}");
  const Result mesh = run({"render", "mesh.json", "-q"});
  EXPECT_EQ(mesh.status, 2);
  EXPECT_FALSE(hasRawControl(mesh.err)) << mesh.err;
  EXPECT_NE(mesh.err.find("a\\e]0;owned\\a\\rrender OK.obj"), std::string::npos) << mesh.err;

  write("uri.gltf", triangleGltf("b%1B%5B2K%07%0D.bin"));
  const Result uri = run({"render", "uri.gltf", "-q"});
  EXPECT_EQ(uri.status, 2);
  EXPECT_FALSE(hasRawControl(uri.err)) << uri.err;
  EXPECT_NE(uri.err.find("b\\e[2K\\a\\r.bin"), std::string::npos) << uri.err;
}

// --stats' peak_rss_bytes came from getrusage's ru_maxrss, which Linux carries across fork and
// exec: rt started by a process holding 512 MiB reported at least that. It is now rt's own peak
// (VmHWM, afresh at exec): a 16×12 render of one sphere stays far below 256 MiB, sanitizers too.
TEST_F(CliOutputs, StatsPeakMemoryIsRtsOwnNotItsParents) {
  write("s.json", kScene);
  std::vector<char> held(size_t(512) << 20);
  for (size_t i = 0; i < held.size(); i += 4096) held[i] = char(i >> 12);  // resident
  const Result r = run({"render", "s.json", "-q", "-o", "s.png", "--stats", "stats.json"});
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string stats = slurp(dir_ / "stats.json");
  const size_t at = stats.find("\"peak_rss_bytes\":");
  ASSERT_NE(at, std::string::npos) << stats;
  const double peak = std::stod(stats.substr(at + std::string("\"peak_rss_bytes\":").size()));
  EXPECT_GT(peak, 1e6);  // something was measured
  EXPECT_LT(peak, double(size_t(256) << 20)) << "the parent holds " << held.size() << " bytes";
  EXPECT_EQ(held[4096 * 7], char(7));
}
