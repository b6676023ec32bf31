// Output targets: what is refused before any work, streams written in place, replaced files that
// keep their mode, temporary names that fit, and no temporary file left by a signal at any point.
#include "output_target.h"

#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "image_output.h"
#include "input_error.h"
#include "temp_dir.h"
#include "temporary_file.h"

namespace fs = std::filesystem;

namespace {

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

std::set<std::string> entries(const fs::path& dir) {
  std::set<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.insert(e.path().filename().string());
  return names;
}

class OutputTargetTest : public ::testing::Test {
 protected:
  const rt::test::TempDir tmp_{"rt_output_target_test"};
  const fs::path dir_ = tmp_.path();
};

std::string messageOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(TemporaryName, FitsTheNameLimitAtACharacterBoundary) {
  EXPECT_EQ(rt::temporaryNameFor("out.png", "abcdef", 255), ".out.png.tmp-abcdef");
  const std::string longest(255, 'a');
  const std::string t = rt::temporaryNameFor(longest, "abcdef", 255);
  EXPECT_EQ(t.size(), 255u);
  EXPECT_EQ(t, "." + std::string(243, 'a') + ".tmp-abcdef");
  // "é" is two bytes: a cut through it backs off to before it.
  const std::string accented = std::string(242, 'a') + "\xC3\xA9" + "tail.png";
  EXPECT_EQ(rt::temporaryNameFor(accented, "abcdef", 255),
            "." + std::string(242, 'a') + ".tmp-abcdef");
}

// Output names of 244 to 255 bytes failed: ".<name>.tmp-XXXXXX" passed NAME_MAX.
TEST_F(OutputTargetTest, EveryNameUpToNameMaxIsWritten) {
  for (size_t length : {size_t(243), size_t(244), size_t(250), size_t(255)}) {
    const fs::path p = dir_ / (std::string(length - 4, 'n') + ".png");
    EXPECT_NO_THROW(rt::writeImage(p, rt::Framebuffer(2, 2))) << length;
    EXPECT_TRUE(fs::is_regular_file(p)) << length;
    fs::remove(p);
  }
  const fs::path tooLong = dir_ / (std::string(252, 'n') + ".png");
  const std::string m = messageOf([&] { rt::OutputTarget::prepare(tooLong); });
  EXPECT_NE(m.find("is 256 bytes, longer than the file system's 255"), std::string::npos) << m;
  EXPECT_TRUE(entries(dir_).empty());
}

TEST_F(OutputTargetTest, RefusesFoldersDevicesAndNonFolderParentsBeforeWriting) {
  fs::create_directory(dir_ / "taken.json");
  std::ofstream(dir_ / "file") << "x";
  EXPECT_THROW(rt::OutputTarget::prepare(dir_ / "taken.json"), rt::InputError);
  EXPECT_THROW(rt::OutputTarget::prepare(dir_ / "file" / "sub" / "a.json"), rt::InputError);
  EXPECT_THROW(rt::OutputTarget::prepare(dir_ / ".."), rt::InputError);
  EXPECT_EQ(entries(dir_), (std::set<std::string>{"taken.json", "file"}));
  if (fs::is_block_file("/dev/loop0")) {
    EXPECT_THROW(rt::OutputTarget::prepare("/dev/loop0"), rt::InputError);
  }
}

TEST_F(OutputTargetTest, SymlinkedDefaultFolderIsRefused) {
  fs::create_directory(dir_ / "elsewhere");
  fs::create_directory_symlink(dir_ / "elsewhere", dir_ / "out");
  const std::string m = messageOf(
      [&] { rt::OutputTarget::prepare(dir_ / "out" / "x.png", {.refuseSymlinkedFolder = true}); });
  EXPECT_NE(m.find("symbolic link"), std::string::npos) << m;
  // A folder the user names through a link is theirs to choose.
  EXPECT_NO_THROW(rt::writeImage(dir_ / "out" / "x.png", rt::Framebuffer(1, 1)));
  EXPECT_TRUE(fs::exists(dir_ / "elsewhere" / "x.png"));
}

TEST_F(OutputTargetTest, StreamsAreWrittenInPlaceWithEveryWriteChecked) {
  const rt::OutputTarget full = rt::OutputTarget::prepare("/dev/full");
  EXPECT_TRUE(full.isStream());
  const std::string m = messageOf([&] { rt::writeTextFile(full, "{}\n"); });
  EXPECT_NE(m.find("cannot write /dev/full: No space left on device"), std::string::npos) << m;
  const rt::OutputTarget null = rt::OutputTarget::prepare("/dev/null");
  EXPECT_NO_THROW(rt::writeTextFile(null, "{}\n"));
  EXPECT_TRUE(fs::is_character_file("/dev/null"));  // not replaced by a file
}

TEST_F(OutputTargetTest, AReplacedFileKeepsItsModeAndASymlinkIsReplacedNotFollowed) {
  const fs::path secret = dir_ / "secret.json", link = dir_ / "link.json";
  std::ofstream(secret) << "old";
  ASSERT_EQ(::chmod(secret.c_str(), 0600), 0);
  rt::writeTextFile(rt::OutputTarget::prepare(secret), "new");
  struct stat st {};
  ASSERT_EQ(::stat(secret.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  EXPECT_EQ(slurp(secret), "new");

  fs::create_symlink(secret, link);
  rt::writeTextFile(rt::OutputTarget::prepare(link), "through the link?");
  EXPECT_FALSE(fs::is_symlink(link));
  EXPECT_EQ(slurp(link), "through the link?");
  EXPECT_EQ(slurp(secret), "new");
}

TEST_F(OutputTargetTest, AnInputUnderAnyNameIsRefused) {
  const fs::path texture = dir_ / "texture.png", alias = dir_ / "alias.png";
  std::ofstream(texture) << "texels";
  fs::create_hard_link(texture, alias);
  struct stat st {};
  ASSERT_EQ(::stat(texture.c_str(), &st), 0);
  const rt::FileIdentity inputs[] = {{1, 2}, {uint64_t(st.st_dev), uint64_t(st.st_ino)}};
  for (const fs::path& p : {texture, alias}) {
    const std::string m =
        messageOf([&] { rt::OutputTarget::prepare(p).refuseIfAnyOf(inputs, "the image"); });
    EXPECT_NE(m.find("would replace a file this render reads"), std::string::npos) << m;
  }
  EXPECT_NO_THROW(rt::OutputTarget::prepare(dir_ / "new.png").refuseIfAnyOf(inputs, "the image"));
  EXPECT_TRUE(rt::OutputTarget::prepare(texture).sameAs(rt::OutputTarget::prepare(alias)));
  EXPECT_FALSE(
      rt::OutputTarget::prepare(texture).sameAs(rt::OutputTarget::prepare(dir_ / "n.png")));
}

// A signal the instant the temporary file exists (before a byte is written, where a name
// registered after mkstemp left an empty file) removes it, whichever thread takes it: SIGINT,
// and SIGQUIT (whose default action dumps core: none is written, RLIMIT_CORE is 0).
[[noreturn]] void writeSignalledAtCreation(const fs::path& target, int sig) {
  static int signalToRaise;
  signalToRaise = sig;
  rlimit noCore{0, 0};
  ::setrlimit(RLIMIT_CORE, &noCore);
  rt::TemporaryFile::afterCreate = [] { std::raise(signalToRaise); };
  rt::writeImage(target, rt::Framebuffer(8, 8));
  std::_Exit(0);  // not reached
}

TEST_F(OutputTargetTest, ASignalAtTheTemporaryFilesCreationLeavesNothing) {
  for (int sig : {SIGINT, SIGQUIT, SIGTERM, SIGHUP}) {
    const fs::path target = dir_ / "img.png";
    std::ofstream(target) << "previous";
    EXPECT_EXIT(writeSignalledAtCreation(target, sig), ::testing::KilledBySignal(sig), "") << sig;
    EXPECT_EQ(slurp(target), "previous") << sig;
    EXPECT_EQ(entries(dir_), std::set<std::string>{"img.png"}) << sig;
  }
}
