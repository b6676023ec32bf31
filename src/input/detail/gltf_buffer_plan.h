// Which glTF buffers rt reads itself instead of tinygltf, and the JSON tinygltf parses instead.
//
// tinygltf copies every buffer it loads into a vector of its own: a GLB's BIN chunk beside the
// file's bytes, and an external file once per buffer naming it (60 buffers naming one 20 MB file
// held 60 copies). So before it parses, each such buffer is replaced in the JSON by a one-byte
// data URI; an image stored in one of their buffer views is pointed at a one-byte view of one
// more such buffer (tinygltf hands those bytes to our image callback, which leaves them: such an
// image is read later through checkedRange). After the parse the model is put back as the file
// wrote it, and the buffers' bytes are the BIN chunk where the file's bytes lie and each file's
// bytes as SceneFiles shares them (gltf_parse.cpp). Data URIs stay tinygltf's to decode.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <tiny_gltf.h>

namespace rt::gltf {

struct BufferPlan {
  // A buffer whose bytes rt reads: the BIN chunk, or the file its uri names.
  struct Own {
    size_t buffer = 0;
    size_t byteLength = 0;
    bool bin = false;
    std::string uri;  // percent-decoded (RFC 3986: %XX only; '+' is itself)
  };
  std::vector<Own> own;
  // Images pointed at the placeholder view, with the bufferView each names.
  std::vector<std::pair<size_t, int>> images;
  size_t buffers = 0;            // as the file lists them
  bool placeholderView = false;  // a buffer and a view were appended for the images
  std::string json;              // what tinygltf parses instead; empty: the file's own JSON
};

// The plan for `json` (a .gltf, or a GLB's JSON chunk when `binary`). Changes nothing (json
// empty, own empty) when no buffer is the BIN chunk or an external file, and when the JSON does
// not parse: tinygltf then reports where. A buffer whose byteLength checkGltfJson would refuse
// is left alone too.
BufferPlan planBuffers(std::string_view json, bool binary);

// The model tinygltf parsed from plan.json, as the file wrote it: the appended placeholder buffer
// and view removed, the images' buffer views restored. The own buffers' data stay one byte until
// the loader's table replaces them.
void undoPlaceholders(tinygltf::Model& model, const BufferPlan& plan);

// `uri` with each %XX replaced by its byte; a '%' not followed by two hex digits stays.
std::string percentDecoded(std::string_view uri);

}  // namespace rt::gltf
