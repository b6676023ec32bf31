// The manuals against the code: every option `rt render --help` and `rt stability --help` list is
// named in docs/cli.md, and every key and enumerated value the JSON scene reader accepts in
// docs/scene-format.md.
#include <sys/wait.h>

#include <cstdio>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "scene.h"
#include "scene_keys.h"

namespace {

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string output(const std::string& command) {
  std::string out;
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return out;
  char buffer[4096];
  for (size_t n; (n = fread(buffer, 1, sizeof buffer, pipe)) > 0;) out.append(buffer, n);
  const int status = pclose(pipe);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << command;
  return out;
}

// The long options of a --help text: "--name" at the start of an option line (after "-x,").
std::set<std::string> helpOptions(const std::string& help) {
  std::set<std::string> options;
  const std::regex line(R"(^\s+(?:-[a-zA-Z],)?(--[a-z][a-z0-9-]*))");
  std::istringstream lines(help);
  for (std::string l; std::getline(lines, l);) {
    std::smatch m;
    if (std::regex_search(l, m, line)) options.insert(m[1]);
  }
  return options;
}

// `name` as code in Markdown: `name` or `name …` (an option with its value).
bool namedAsCode(const std::string& text, const std::string& name) {
  std::string code(1, '`');
  code += name;
  for (const char end : {'`', ' '})
    if (text.find(code + end) != std::string::npos) return true;
  return false;
}

// name between double quotes, as a JSON string value is written.
std::string quoted(std::string_view name) {
  std::string q(1, '"');
  q += name;
  q += '"';
  return q;
}

const std::string kDocs = std::string(RT_SOURCE_DIR) + "/docs/";

}  // namespace

TEST(Docs, CliPageNamesEveryOption) {
  const std::string page = slurp(kDocs + "cli.md");
  ASSERT_FALSE(page.empty());
  size_t checked = 0;
  for (const char* command : {"render", "stability"}) {
    const std::set<std::string> options =
        helpOptions(output(std::string(RT_BINARY) + " " + command + " --help"));
    EXPECT_GT(options.size(), 2u) << command;  // the parser found the option lines
    for (const std::string& option : options) {
      if (option == "--help") continue;
      EXPECT_TRUE(namedAsCode(page, option))
          << "docs/cli.md does not name rt " << command << " " << option;
      ++checked;
    }
  }
  EXPECT_GE(checked, 30u);  // rt render has more than 30 options: the help text was parsed
}

TEST(Docs, SceneFormatPageNamesEveryKeyAndValue) {
  const std::string page = slurp(kDocs + "scene-format.md");
  ASSERT_FALSE(page.empty());
  size_t checked = 0;
  for (const auto& list : rt::scene_keys::kAll)
    for (std::string_view key : list.keys) {
      EXPECT_TRUE(namedAsCode(page, std::string(key)) || namedAsCode(page, quoted(key)))
          << "docs/scene-format.md does not name the " << list.where << " key " << key;
      ++checked;
    }
  const auto values = [&](const auto& names, const char* what) {
    for (const auto& n : names) {
      EXPECT_TRUE(namedAsCode(page, quoted(n.name)) || namedAsCode(page, std::string(n.name)))
          << "docs/scene-format.md does not name the " << what << " " << n.name;
      ++checked;
    }
  };
  values(rt::kAntialiasingNames, "image.aa value");
  values(rt::kProjectionNames, "camera.projection value");
  values(rt::kSpecularModelNames, "render.specular_model value");
  values(rt::kFresnelModelNames, "fresnel value");
  EXPECT_GE(checked, 90u);
}

// The test above would pass on a page without code spans if namedAsCode were too lenient.
TEST(Docs, NamedAsCodeNeedsTheBackticks) {
  EXPECT_TRUE(namedAsCode("use `--spp N` to", "--spp"));
  EXPECT_TRUE(namedAsCode("the `radius` key", "radius"));
  EXPECT_FALSE(namedAsCode("the radius key", "radius"));
  EXPECT_FALSE(namedAsCode("`--sppx`", "--spp"));
}
