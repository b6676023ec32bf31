// Text printed to the terminal: controls and invalid UTF-8 escaped, everything else unchanged.
#include "terminal_text.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

using rt::printable;

TEST(Printable, PlainTextAndValidUtf8PassUnchanged) {
  EXPECT_EQ(printable("scene.json: /objects/0: unknown key \"radius\""),
            "scene.json: /objects/0: unknown key \"radius\"");
  EXPECT_EQ(printable("caf\xC3\xA9 \xE2\x82\xAC \xF0\x9F\x98\x80 a\\b"),
            "caf\xC3\xA9 \xE2\x82\xAC \xF0\x9F\x98\x80 a\\b");
  EXPECT_EQ(printable(""), "");
}

TEST(Printable, ControlsAreNamedEscapes) {
  EXPECT_EQ(printable("a\x1b]0;title\x07\rb"), "a\\e]0;title\\a\\rb");
  EXPECT_EQ(printable("\t\n\v\f\b"), "\\t\\n\\v\\f\\b");
  EXPECT_EQ(printable(std::string("x\0y", 3)), "x\\x00y");
  EXPECT_EQ(printable("\x01\x1f\x7f"), "\\x01\\x1F\\x7F");
}

TEST(Printable, C1ControlsAndInvalidUtf8AreHexEscapes) {
  EXPECT_EQ(printable("\xC2\x9B"
                      "31m"),
            "\\u009B31m");                                           // CSI as one code point
  EXPECT_EQ(printable("\xC2\xA0"), "\xC2\xA0");                      // no-break space is printable
  EXPECT_EQ(printable("\x9B"), "\\x9B");                             // a lone continuation byte
  EXPECT_EQ(printable("\xC3"), "\\xC3");                             // a truncated sequence
  EXPECT_EQ(printable("\xC0\xAF"), "\\xC0\\xAF");                    // overlong '/'
  EXPECT_EQ(printable("\xED\xA0\x80"), "\\xED\\xA0\\x80");           // a surrogate
  EXPECT_EQ(printable("\xF4\x90\x80\x80"), "\\xF4\\x90\\x80\\x80");  // past U+10FFFF
}

TEST(PrintableLines, SplitsAtNewlinesAndEscapesEachLine) {
  EXPECT_EQ(rt::printableLines("one\ntwo\x1b\n\n"), (std::vector<std::string>{"one", "two\\e"}));
  EXPECT_EQ(rt::printableLines(""), std::vector<std::string>{""});
}
