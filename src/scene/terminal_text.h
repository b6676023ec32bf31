// Text from files and arguments made safe to print: a file name or glTF URI holding ESC, BEL or CR
// could otherwise retitle the terminal or overwrite the line with a fake message.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace rt {

// `text` with every C0 control and DEL written as an escape (\e, \a, \b, \t, \n, \v, \f, \r, else
// \xNN), every C1 control (U+0080 to U+009F) as \u00NN and every byte that is not part of valid
// UTF-8 as \xNN. Printable ASCII and valid UTF-8 pass unchanged; so does a backslash.
std::string printable(std::string_view text);

// `text` split at its newlines (empty lines dropped, at least one line kept), each printable().
std::vector<std::string> printableLines(std::string_view text);

}  // namespace rt
