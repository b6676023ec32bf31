// The JSON reader (json_reader.h): the documents it builds are nlohmann's, value for value and
// type for type; its syntax errors are nlohmann's at nlohmann's position; its own errors (duplicate
// keys) name the place at every size; and scene files of 10^5 materials or objects are still read
// whole, their last entry's mistake located by JSON pointer (the loader was quadratic there; its
// speed is left to bench/json_load_scaling.py).
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "input_error.h"
#include "json_reader.h"
#include "scene_loader.h"

namespace fs = std::filesystem;
using namespace rt;

namespace {

const std::string kSource = "scene.json";

std::string parseError(const std::string& text) {
  try {
    parseJson(text, kSource);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

// The same value with the same types throughout (== alone takes 1u for 1 and 1.0 for 1).
void expectSameDocument(const Json& actual, const Json& expected, const std::string& where) {
  ASSERT_EQ(actual.type(), expected.type()) << where;
  if (expected.is_object()) {
    ASSERT_EQ(actual.size(), expected.size()) << where;
    auto a = actual.begin();
    for (auto e = expected.begin(); e != expected.end(); ++e, ++a) {
      ASSERT_EQ(a.key(), e.key()) << where;  // in file order
      expectSameDocument(a.value(), e.value(), where + "/" + e.key());
    }
  } else if (expected.is_array()) {
    ASSERT_EQ(actual.size(), expected.size()) << where;
    for (size_t i = 0; i < expected.size(); ++i)
      expectSameDocument(actual[i], expected[i], where + "/" + std::to_string(i));
  } else if (expected.is_number_float()) {
    const double a = actual.get<double>(), e = expected.get<double>();
    EXPECT_EQ(std::signbit(a), std::signbit(e)) << where;
    EXPECT_EQ(a, e) << where;
  } else {
    EXPECT_EQ(actual, expected) << where;
  }
}

void expectAsNlohmann(const std::string& text) {
  SCOPED_TRACE(text.size() < 200 ? text : text.substr(0, 200) + "...");
  expectSameDocument(parseJson(text, kSource), Json::parse(text), "");
}

TEST(JsonReader, BuildsNlohmannsDocument) {
  for (const char* text : {
           R"({"a": 1, "b": [true, false, null], "c": {"d": "e"}, "": {}})",
           "  \t\r\n[ ]  \n",
           "[{}, [], [[]], {\"x\": []}]",
           "5",
           "\"top\"",
           "true",
           "null",
           "\xEF\xBB\xBF{\"bom\": 1}",  // a byte-order mark, which nlohmann skips
           R"(["\"\\\/\b\f\n\r\t", "\u0041\u00e9\u20AC\u0000x", "\ud83d\ude00", "\uD834\uDD1E"])",
           "[\"\xC3\xA9\xE2\x82\xAC\xF0\x9F\x98\x80\xED\x9F\xBF\xEF\xBF\xBF\xF4\x8F\xBF\xBF\"]",
           "[0, -0, -0.0, 0.0, 1e5, 1E+5, 1e-5, 2.5E-3, 0.1, 3.14159265358979323846]",
           "[18446744073709551615, 18446744073709551616, 9223372036854775807, "
           "-9223372036854775808, -9223372036854775809, 123456789012345678901234567890]",
           "[1.7976931348623157e308, 2.2250738585072014e-308, 2.2250738585072011e-308, "
           "4.9e-324, 2e-324, 1e-400, -1e-400]",
       })
    expectAsNlohmann(text);
}

TEST(JsonReader, ReadsRandomNumbersAsNlohmann) {
  std::mt19937_64 random(20);
  std::string text = "[";
  char buffer[64];
  for (int i = 0; i < 3000; ++i) {
    const uint64_t bits = random();
    double d;
    std::memcpy(&d, &bits, sizeof d);
    if (!std::isfinite(d)) continue;
    const char* format = i % 3 == 0 ? "%.17g," : i % 3 == 1 ? "%.6e," : "%.3f,";
    std::snprintf(buffer, sizeof buffer, format, i % 3 == 2 ? std::fmod(d, 1e6) : d);
    text += buffer;
    std::snprintf(buffer, sizeof buffer, "%lld,%llu,", static_cast<long long>(bits),
                  static_cast<unsigned long long>(bits));
    text += buffer;
  }
  text += "0]";
  expectAsNlohmann(text);
}

TEST(JsonReader, LargeObjectsAndArraysKeepTheirOrder) {
  std::string object = "{", array = "[";
  for (int i = 0; i < 3000; ++i) {
    const std::string n = std::to_string(i);
    object.append(i ? ",\"k" : "\"k").append(std::to_string(2999 - i)).append("\": [");
    object.append(n).append("]");
    array.append(i ? "," : "").append(n);
  }
  expectAsNlohmann(object + "}");
  expectAsNlohmann(array + "]");
  expectAsNlohmann("{\"a\": " + array + "], \"b\": " + object + "}}");
}

// nlohmann's own position and reason, computed here by nlohmann itself.
std::string nlohmannsMessage(const std::string& text) {
  try {
    const Json parsed = Json::parse(text);
    (void)parsed;
  } catch (const Json::parse_error& e) {
    const std::string what = e.what();
    const size_t reason = what.find(": ", what.find("column ")) + 2;
    size_t line = 1, lineStart = 0;
    const size_t offset = std::min(e.byte - 1, text.size());  // e.byte counts the offending byte
    for (size_t i = 0; i < offset; ++i)
      if (text[i] == '\n') {
        ++line;
        lineStart = i + 1;
      }
    return kSource + ":" + std::to_string(line) + ":" + std::to_string(offset - lineStart + 1) +
           ": " + what.substr(reason);
  }
  return "(no error)";
}

TEST(JsonReader, SyntaxErrorsAreNlohmannsAtItsPosition) {
  for (const std::string& text : {
           std::string("[\"\xC0\xAF\"]"),
           std::string("[\"\xE0\x80\x80\"]"),
           std::string("[\"\xED\xA0\x80\"]"),
           std::string("[\"\xF4\x90\x80\x80\"]"),
           std::string("[\"\xF5\"]"),
           std::string("[\"\xC3\"]"),
           std::string("[\"\x80\"]"),
           std::string("[\"a\tb\"]"),
           std::string("[\"\\ud800\"]"),
           std::string("[\"\\udc00\"]"),
           std::string("[\"\\ud800\\u0041\"]"),
           std::string("[\"\\x\"]"),
           std::string("[\"\\u12g4\"]"),
           std::string("[01]"),
           std::string("[1.]"),
           std::string("[-]"),
           std::string("[1e]"),
           std::string("[.5]"),
           std::string("[+1]"),
           std::string("[1,]"),
           std::string("{\"a\":1,}"),
           std::string("{\"a\" 1}"),
           std::string("{a: 1}"),
           std::string("[tru]"),
           std::string("[nul"),
           std::string("\xEF\xBB"),
           std::string("[1]\n[2]"),
           std::string("{\"a\": [1, 2}"),
           std::string("[\"open"),
           std::string("[1 2]"),
           std::string("\n\n  {\"x\":\n  [1, 2, @]}"),
           std::string(1, '\0'),
       })
    EXPECT_EQ(parseError(text).substr(0, nlohmannsMessage(text).size()), nlohmannsMessage(text))
        << text;
}

TEST(JsonReader, ErrorsWithoutAPositionNameThePointer) {
  EXPECT_EQ(parseError(R"({"a": {"b": [0, 1, {"c": 1e999}]}})"),
            "scene.json: /a/b/2/c: number overflow parsing '1e999'");
  EXPECT_EQ(parseError(R"([1, {"x": 1, "x": 2}])"), "scene.json: /1/x: duplicate key \"x\"");
  // Objects past 16 members look their keys up in a hash set: the boundary either side, and far.
  for (const int before : {15, 16, 17, 5000}) {
    std::string text = "{\"list\": [{}, {";
    for (int i = 0; i < before; ++i) text += "\"k" + std::to_string(i) + "\": " + "0, ";
    text += "\"k" + std::to_string(before - 1) + "\": 1}]}";
    EXPECT_EQ(parseError(text), "scene.json: /list/1/k" + std::to_string(before - 1) +
                                    ": duplicate key \"k" + std::to_string(before - 1) + "\"")
        << before;
  }
  EXPECT_EQ(parseError(std::string(64, '[') + std::string(64, ']')), "(no error)");
  EXPECT_EQ(parseError(std::string(65, '[') + std::string(65, ']')),
            "scene.json: nesting deeper than 64 levels");
}

// ---- the texts RapidJSON reads otherwise than nlohmann, or not at all ----

// Whatever nlohmann makes of `text`, parseJson makes of it: the same document, the same syntax
// error at the same place, or the same overflow.
void expectSameOutcome(const std::string& text) {
  SCOPED_TRACE(::testing::PrintToString(text.size() < 200 ? text : text.substr(0, 200) + "..."));
  try {
    const Json expected = Json::parse(text);
    expectSameDocument(parseJson(text, kSource), expected, "");
  } catch (const Json::parse_error&) {
    const std::string expected = nlohmannsMessage(text);
    EXPECT_EQ(parseError(text).substr(0, expected.size()), expected);
  } catch (const Json::out_of_range& e) {  // number overflow, as "<pointer>: <nlohmann's reason>"
    const std::string what = e.what(), reason = what.substr(what.find("] ") + 2);
    const std::string actual = parseError(text);
    EXPECT_EQ(actual.substr(actual.size() - std::min(actual.size(), reason.size())), reason);
  }
}

TEST(JsonReader, NumbersAtDoublesEdgesAsNlohmann) {
  for (const std::string& number : std::vector<std::string>{"-0",
                                                            "-0.0",
                                                            "-0e0",
                                                            "0e-999",
                                                            "1e308",
                                                            "1e309",
                                                            "1e400",
                                                            "-1e400",
                                                            "0.001e310",
                                                            "100e307",
                                                            "1e-400",
                                                            "4.9e-324",
                                                            "2.4703282292062328e-324",
                                                            "18446744073709551616",
                                                            "-18446744073709551616",
                                                            "18446744073709551616e0",
                                                            "-9223372036854775808",
                                                            "-9223372036854775809",
                                                            "1" + std::string(308, '0'),
                                                            "1" + std::string(309, '0'),
                                                            "1" + std::string(400, '0') + "e-300",
                                                            "0." + std::string(400, '0') + "1",
                                                            "1." + std::string(400, '9')})
    expectSameOutcome("{\"n\": [" + number + "]}");
}

TEST(JsonReader, SurrogatesAsNlohmann) {
  for (const char* escapes : {R"(\ud800\udc00)", R"(\udbff\udfff)", R"(\udc00)", R"(\udfff)",
                              R"(a\udc00b)", R"(\ud800)", R"(\ud800\ud800)", R"(\udc00\ud800)",
                              R"(\ud800\n)", R"(\ud800\u0041)", R"(\ud7ff\ue000)"}) {
    expectSameOutcome(std::string("[\"") + escapes + "\"]");
    expectSameOutcome(std::string("{\"") + escapes + "\": 1}");
  }
}

// Every lead byte of a multi-byte sequence with the second byte at each range's edge (or any
// second byte before valid continuations), then ends of strings and third and fourth bytes at
// their edges: RapidJSON's UTF-8 check refuses what nlohmann's lexer refuses.
TEST(JsonReader, Utf8SequencesAsNlohmann) {
  const unsigned char edges[] = {0x00, 0x22, 0x7F, 0x80, 0x8F, 0x90, 0x9F, 0xA0, 0xBF, 0xC0, 0xFF};
  const unsigned char tails[] = {0x7F, 0x80, 0xBF, 0xC0};
  for (int lead = 0x80; lead <= 0xFF; ++lead) {
    const std::string open = "[\"" + std::string(1, char(lead));
    for (int second = 0; second <= 0xFF; ++second)
      expectSameOutcome(open + char(second) + "\x80\x80\"]");
    for (const unsigned char second : edges) {
      expectSameOutcome(open + char(second) + "\"]");
      for (const unsigned char third : tails) {
        expectSameOutcome(open + char(second) + char(third) + "\"]");
        for (const unsigned char fourth : tails)
          expectSameOutcome(open + char(second) + char(third) + char(fourth) + "\"]");
      }
    }
  }
}

// A NUL byte outside a string ends the text for nlohmann as for RapidJSON; inside one it is an
// error.
TEST(JsonReader, NulBytesTrailingTextAndNestingAsNlohmann) {
  using namespace std::string_literals;
  for (const std::string& text :
       {"[1]\0"s, "[1]\0[2]"s, "[1] \0 x"s, "\0[1]"s, "[1,\0 2]"s, "[\"a\0b\"]"s, "{\"a\0\": 1}"s,
        "{\"a\": 1}\0"s, "\"\0"s, "[1] x"s, "{} {}"s, "1 2"s, "[1]]"s, "\"a\"\"b\""s, "[1] //"s,
        "[1]\n\n  ,"s, "nulll"s, "[1] \xEF\xBB\xBF"s})
    expectSameOutcome(text);
  // Nesting far beyond the builder's limit, closed or not: the builder stops at the 65th level.
  for (const std::string& open : {"["s, "{\"a\":"s, "[{\"a\":"s}) {
    std::string deep;
    for (int i = 0; i < 100000; ++i) deep += open;
    EXPECT_EQ(parseError(deep), "scene.json: nesting deeper than 64 levels");
  }
  // A syntax error before the limit is nlohmann's.
  expectSameOutcome(std::string(30, '[') + "x" + std::string(100000, '['));
}

// ---- whole scenes of 10^5 entries ----

class LargeScene : public ::testing::Test {
 protected:
  fs::path write(const std::string& text) {
    const fs::path file =
        fs::temp_directory_path() /
        ("rt_json_reader_" + std::to_string(::getpid()) + "_" +
         ::testing::UnitTest::GetInstance()->current_test_info()->name() + ".json");
    std::ofstream(file, std::ios::binary) << text;
    files_.push_back(file);
    return file;
  }
  std::string error(const std::string& text) {
    std::vector<std::string> warnings;
    try {
      loadScene(write(text), warnings);
    } catch (const InputError& e) {
      const std::string message = e.what();
      const size_t colon = message.find(": ");  // the temporary file's name
      return message.substr(colon + 2);
    }
    return "(no error)";
  }
  void TearDown() override {
    for (const fs::path& file : files_) fs::remove(file);
  }
  std::vector<fs::path> files_;
};

constexpr int kEntries = 100000;
const std::string kSphere = R"({"type": "sphere"})";

std::string materials(int count, const std::string& last) {
  std::string text = "{\"materials\": {";
  for (int i = 0; i < count - 1; ++i)
    text += "\"m" + std::to_string(i) + "\": {\"diffuse\": [0.5, 0.5, 0.5]},\n";
  return text + "\"m" + std::to_string(count - 1) + "\": " + last + "},\n";
}

// Sphere i names material m<i % materialCount>.
std::string spheres(int count, const std::string& last, int materialCount = kEntries) {
  std::string text = "\"objects\": [";
  for (int i = 0; i < count - 1; ++i)
    text += "{\"type\": \"sphere\", \"center\": [" + std::to_string(i) +
            ", 0, 0], \"radius\": 0.5, \"material\": \"m" + std::to_string(i % materialCount) +
            "\"},\n";
  return text + last + "]}";
}

TEST_F(LargeScene, EveryMaterialAndObjectIsRead) {
  std::vector<std::string> warnings;
  const Scene scene =
      loadScene(write(materials(kEntries, R"({"diffuse": [0.25, 0.5, 1]})") +
                      spheres(kEntries, R"({"type": "sphere", "material": "m99999"})")),
                warnings);
  ASSERT_EQ(scene.materials.size(), size_t(kEntries) + 1);  // and the built-in default
  ASSERT_EQ(scene.spheres.size(), size_t(kEntries));
  EXPECT_EQ(scene.materialNames[kEntries], "m99999");
  EXPECT_EQ(scene.materials[kEntries].diffuse, Color(0.25f, 0.5f, 1.0f));
  EXPECT_EQ(scene.spheres[kEntries - 1].material, uint32_t(kEntries));
  EXPECT_EQ(scene.spheres[54321].material, uint32_t(54322));
  EXPECT_EQ(scene.spheres[54321].center, glm::vec3(54321.0f, 0.0f, 0.0f));
}

TEST_F(LargeScene, TheLastEntrysMistakeIsLocated) {
  EXPECT_EQ(error(materials(kEntries, R"({"diffuse": [0.5, -1, 0.5]})") + spheres(1, kSphere)),
            "/materials/m99999/diffuse/1: colour components must be >= 0, got -1");
  EXPECT_EQ(error(materials(1, "{}") +
                  spheres(kEntries, R"({"type": "sphere", "radius": 0, "material": "m0"})", 1)),
            "/objects/99999/radius: must be > 0, got 0");
  EXPECT_EQ(error(materials(kEntries, "{}") +
                  spheres(kEntries, R"({"type": "sphere", "material": "m100000"})")),
            "/objects/99999/material: unknown material \"m100000\"; did you mean \"m10000\"?");
  EXPECT_EQ(error(materials(kEntries, R"({}, "m5": {})") + spheres(1, kSphere)),
            "/materials/m5: duplicate key \"m5\"");
}

// As the reader always has: a colour (or other vector in float) names its last bad component, a
// position (read in double) its first.
TEST_F(LargeScene, OfSeveralBadComponentsOneIsNamed) {
  const std::string message =
      error(R"({"materials": {"m": {"diffuse": [1e39, 0, -1e39]}}, )"
            R"("objects": [{"type": "sphere", "center": [1e39, 0, -1e39]}]})");
  EXPECT_EQ(message.substr(0, message.find('\n')),
            "/materials/m/diffuse/2: number -1e+39 is outside the float range");
  EXPECT_NE(message.find(": /objects/0/center/0: number 1e+39 is outside the float range"),
            std::string::npos);
}

TEST_F(LargeScene, AnObjectOfUnknownKeysReportsTheFirst) {
  std::string text = "{";
  for (int i = 0; i < kEntries; ++i) text += (i ? ", \"k" : "\"k") + std::to_string(i) + "\": 0";
  const std::string message = error(text + "}");
  EXPECT_EQ(message.substr(0, message.find('\n')),
            "/k0: unknown key \"k0\" (expected one of image, camera, render, materials, lights, "
            "objects)");
  EXPECT_NE(message.find("more errors follow; only the first 20 are shown"), std::string::npos);
}

}  // namespace
