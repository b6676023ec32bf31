#include "obj_materials.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <map>
#include <set>

#include "image_decoder.h"
#include "input_error.h"

namespace rt::obj {
namespace {

namespace fs = std::filesystem;

bool mtlBlank(char ch) { return ch == ' ' || ch == '\t'; }

// The keys rt does not use, reported once per file: at most this many are named.
constexpr size_t kUnusedKeysNamed = 12;

// One line of a .mtl file split into blank-separated words, a comment ('#' at the start or after
// a blank) left out.
struct MtlLine {
  std::string_view text;  // the line up to its comment
  std::vector<std::string_view> words;
  size_t number = 0;
};

MtlLine splitMtlLine(std::string_view line, size_t number) {
  MtlLine out{line, {}, number};
  for (size_t i = 0; i < line.size(); ++i)
    if (line[i] == '#' && (i == 0 || mtlBlank(line[i - 1]))) {
      out.text = line.substr(0, i);
      break;
    }
  const std::string_view t = out.text;
  for (size_t i = 0; i < t.size();) {
    while (i < t.size() && mtlBlank(t[i])) ++i;
    const size_t start = i;
    while (i < t.size() && !mtlBlank(t[i])) ++i;
    if (i > start) out.words.push_back(t.substr(start, i - start));
  }
  return out;
}

// What follows the key: from the second word to the line's end, without surrounding blanks.
std::string_view afterKey(const MtlLine& line, size_t word = 1) {
  if (line.words.size() <= word) return {};
  const size_t start = size_t(line.words[word].data() - line.text.data());
  std::string_view rest = line.text.substr(start);
  while (!rest.empty() && mtlBlank(rest.back())) rest.remove_suffix(1);
  return rest;
}

std::optional<double> parseNumber(std::string_view word) {
  if (!word.empty() && word.front() == '+') word.remove_prefix(1);
  double value = 0.0;
  const auto [end, error] = std::from_chars(word.data(), word.data() + word.size(), value);
  if (error != std::errc() || end != word.data() + word.size() || !std::isfinite(value))
    return std::nullopt;
  return value;
}

struct MtlReader {
  const std::string& name;
  std::vector<std::string>& warnings;
  std::set<std::string> unused{};
  size_t unusedKeys = 0;
  bool warnedOptions = false, warnedBoth = false;

  [[noreturn]] void fail(const MtlLine& line, const std::string& message) const {
    throw InputError(name + ":" + std::to_string(line.number) + ": " + message);
  }
  float number(const MtlLine& line, size_t word) const {
    const std::string key(line.words[0]);
    if (word >= line.words.size()) fail(line, key + ": a number is missing");
    const std::optional<double> x = parseNumber(line.words[word]);
    if (!x || std::fabs(*x) > double(std::numeric_limits<float>::max()))
      fail(line, key + ": malformed number \"" +
                     printable(std::string(line.words[word].substr(0, 32))) + "\"");
    return float(*x);
  }
  // "Kd r g b" or "Kd r" (grey), components ≥ 0.
  Color color(const MtlLine& line) const {
    const std::string key(line.words[0]);
    if (line.words.size() != 2 && line.words.size() != 4)
      fail(line, key + ": expected 1 or 3 numbers, got " + std::to_string(line.words.size() - 1));
    Color c(number(line, 1));
    if (line.words.size() == 4) c = Color(c.x, number(line, 2), number(line, 3));
    if (c.x < 0.0f || c.y < 0.0f || c.z < 0.0f) fail(line, key + ": colours must be >= 0");
    return c;
  }
  // "d 0.5", "d -halo 0.5" (the halo is not used), in [0, 1].
  float fraction(const MtlLine& line) const {
    const size_t word = line.words.size() > 2 && line.words[1] == "-halo" ? 2 : 1;
    const float x = number(line, word);
    if (!(x >= 0.0f && x <= 1.0f)) fail(line, std::string(line.words[0]) + ": must be in [0, 1]");
    return x;
  }
  // map_Kd's file name after its options (-s 1 1 1, -clamp on, ...), which are not used.
  std::string mapName(const MtlLine& line) {
    size_t w = 1;
    const size_t n = line.words.size();
    while (w + 1 < n && line.words[w].size() > 1 && line.words[w][0] == '-' &&
           !parseNumber(line.words[w])) {
      const std::string_view option = line.words[w++];
      const bool word = option == "-imfchan" || option == "-type" || option == "-colorspace";
      for (int k = 0; k < (word ? 1 : 3) && w + 1 < n; ++k) {
        const std::string_view arg = line.words[w];
        if (!word && !parseNumber(arg) && arg != "on" && arg != "off") break;
        ++w;
      }
      if (!warnedOptions)
        warnings.push_back(name + ":" + std::to_string(line.number) +
                           ": texture options (such as " + printable(std::string(option)) +
                           ") are not used");
      warnedOptions = true;
    }
    if (w >= n) fail(line, "map_Kd: no file name");
    return std::string(afterKey(line, w));
  }
  void noteUnused(std::string_view key) {
    ++unusedKeys;
    if (unused.size() < kUnusedKeysNamed) unused.emplace(key);
  }
  void warnUnused() const {
    if (unused.empty()) return;
    std::string list;
    for (const std::string& key : unused) list += (list.empty() ? "" : ", ") + printable(key);
    if (unusedKeys > unused.size() && unused.size() == kUnusedKeysNamed) list += ", ...";
    warnings.push_back(name + ": keys not used: " + list);
  }

  // One line of a material's definition into m (d and Tr: d wins when both are given).
  void apply(const MtlLine& line, MtlMaterial& m, bool& hasD) {
    const std::string_view key = line.words[0];
    Material& mat = m.material;
    if (key == "Kd") {
      mat.diffuse = color(line);
    } else if (key == "Ks") {
      mat.specular = color(line);
    } else if (key == "Ke") {
      mat.emission = color(line);
    } else if (key == "Ns") {
      mat.shininess = std::clamp(number(line, 1), 1.0f, 1e4f);
    } else if (key == "Ni") {
      const float ior = number(line, 1);
      mat.ior = ior >= 1.0f ? ior : 1.5f;  // 0 (often written for "unset") and below 1
    } else if (key == "d" || key == "Tr") {
      const bool d = key == "d";
      const float dissolve = d ? fraction(line) : 1.0f - fraction(line);
      if (hasD && !d) {
        if (!warnedBoth && Color(1.0f - dissolve) != mat.transmit)
          warnings.push_back(name + ":" + std::to_string(line.number) +
                             ": d and Tr disagree; d is used");
        warnedBoth = warnedBoth || Color(1.0f - dissolve) != mat.transmit;
        return;
      }
      hasD = hasD || d;
      mat.transmit = Color(1.0f - dissolve);
    } else if (key == "map_Kd") {
      m.diffuseMap = mapName(line);
      m.diffuseMapLine = line.number;
    } else {
      noteUnused(key);
    }
  }
};

}  // namespace

void parseMtl(std::string_view text, const std::string& name,
              const std::unordered_map<std::string, uint32_t>& wanted,
              std::vector<std::optional<MtlMaterial>>& found, std::vector<std::string>& warnings,
              size_t library) {
  MtlReader reader{name, warnings};
  MtlMaterial scratch;  // a material no face uses is checked, then dropped
  MtlMaterial* current = nullptr;
  bool hasD = false;
  size_t number = 1;
  for (size_t at = 0; at < text.size(); ++number) {
    size_t end = at;
    while (end < text.size() && text[end] != '\n' && text[end] != '\r') ++end;
    const MtlLine line = splitMtlLine(text.substr(at, end - at), number);
    at = end + (end + 1 < text.size() && text[end] == '\r' && text[end + 1] == '\n' ? 2 : 1);
    if (line.words.empty()) continue;
    if (line.words[0] == "newmtl") {
      const auto it = wanted.find(std::string(afterKey(line)));
      scratch = MtlMaterial{};
      current = &scratch;
      if (it != wanted.end() && !found[it->second]) {
        current = &found[it->second].emplace();
        current->library = library;
      }
      hasD = false;
      continue;
    }
    if (current) reader.apply(line, *current, hasD);
  }
  reader.warnUnused();
}

namespace {

// Opens `file` (named at `place`) for reading through `files`: its bytes, or null after a warning
// when it cannot be opened. Outside the folder, or opened but not read, is an error.
FileBytes readOptional(SceneFiles& files, const fs::path& folder, const std::string& file,
                       const std::string& place, const std::string& consequence,
                       std::vector<std::string>& warnings) {
  const std::string shown = printable(file);
  std::string reason;
  const ReadFailure failure = files.probe(folder, file, reason);
  if (failure == ReadFailure::Outside)
    throw InputError(place + ": \"" + shown +
                     "\" lies outside the model's folder (rt render --allow-outside-paths "
                     "permits it)");
  if (failure != ReadFailure::None) {
    warnings.push_back(place + ": cannot open \"" + shown + "\": " + reason + "; " + consequence);
    return nullptr;
  }
  ReadResult r = files.read(folder, file);
  if (!r.bytes) throw InputError(place + ": \"" + shown + "\": " + r.reason);
  return r.bytes;
}

}  // namespace

ObjMaterials readObjMaterials(const ObjScan& scan, SceneFiles& files, const fs::path& folder,
                              const std::string& objName, std::vector<std::string>& warnings) {
  std::unordered_map<std::string, uint32_t> wanted;
  for (size_t slot = 0; slot < scan.materialNames.size(); ++slot)
    wanted.emplace(scan.materialNames[slot], uint32_t(slot));
  std::vector<std::optional<MtlMaterial>> found(scan.materialNames.size());
  // Held while the libraries are read: a file named twice (under any name) is read and parsed
  // once, as SceneFiles shares its bytes.
  std::vector<FileBytes> parsed;
  for (size_t li = 0; li < scan.libraries.size() && !wanted.empty(); ++li) {
    const MaterialLibrary& lib = scan.libraries[li];
    FileBytes bytes =
        readOptional(files, folder, lib.name, objName + ":" + std::to_string(lib.line) + ": mtllib",
                     "its materials are not defined", warnings);
    if (!bytes || std::find(parsed.begin(), parsed.end(), bytes) != parsed.end()) continue;
    const std::string_view text(reinterpret_cast<const char*>(bytes->data()), bytes->size());
    parseMtl(text, printable((folder / lib.name).string()), wanted, found, warnings, li);
    parsed.push_back(std::move(bytes));
  }

  ObjMaterials out;
  out.slotMaterial.assign(found.size(), kNoSlot);
  std::map<std::pair<std::string, std::string>, int32_t> decoded;  // (folder, map) → image
  std::vector<std::string> undefined;
  for (size_t s = 0; s < found.size(); ++s) {
    if (!found[s]) {
      undefined.push_back("\"" + printable(scan.materialNames[s]) + "\"");
      continue;
    }
    MtlMaterial& m = *found[s];
    if (!m.diffuseMap.empty()) {
      const std::string& libName = scan.libraries[m.library].name;
      const fs::path mapFolder = (folder / libName).parent_path();
      auto it = decoded.find({mapFolder.string(), m.diffuseMap});
      if (it == decoded.end()) {
        const std::string place = printable((folder / libName).string()) + ":" +
                                  std::to_string(m.diffuseMapLine) + ": map_Kd";
        int32_t image = -1;
        if (const FileBytes bytes = readOptional(files, mapFolder, m.diffuseMap, place,
                                                 "the material is untextured", warnings)) {
          std::string error;
          std::optional<TextureImage> texture = decodeImage(*bytes, m.diffuseMap, true, error);
          if (!texture)
            throw InputError(place + ": cannot decode \"" + printable(m.diffuseMap) +
                             "\": " + error);
          image = int32_t(out.images.size());
          out.images.push_back(std::move(*texture));
        }
        it = decoded.emplace(std::make_pair(mapFolder.string(), m.diffuseMap), image).first;
      }
      m.material.diffuseTexture.image = it->second;
    }
    out.slotMaterial[s] = uint32_t(out.materials.size());
    out.materials.push_back(m.material);
    out.names.push_back(scan.materialNames[s]);
  }
  if (!undefined.empty()) {
    std::string list;
    for (size_t i = 0; i < undefined.size() && i < 4; ++i) list += (i ? ", " : "") + undefined[i];
    if (undefined.size() > 4) list += " and " + std::to_string(undefined.size() - 4) + " more";
    warnings.push_back(
        objName + ": usemtl " + list + " not defined by " +
        (scan.libraries.empty() ? "any .mtl file (no mtllib line)" : "its .mtl files") +
        "; those faces use the object's material");
  }
  return out;
}

}  // namespace rt::obj
