// glTF metallic-roughness materials converted to the Whitted material (the rule:
// docs/scene-format.md, glTF section), their texture references, and the used images decoded.
#include "gltf_materials.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <utility>

#include <glm/mat3x3.hpp>
#include <glm/vec2.hpp>

#include "gltf_buffers.h"
#include "image_decoder.h"

namespace rt::gltf {
namespace {

float positiveOr(const tinygltf::Value& object, const char* key, float fallback) {
  if (!object.IsObject() || !object.Has(key)) return fallback;
  const tinygltf::Value& v = object.Get(key);
  if (!v.IsNumber()) return fallback;
  const double x = v.GetNumberAsDouble();
  return std::isfinite(x) && x >= 0.0 ? float(x) : fallback;
}

// glTF's wrap mode value as ours; anything else is an error naming where.
Wrap wrapMode(const Context& c, int value, const std::string& path) {
  switch (value) {
    case int(Wrap::Repeat): return Wrap::Repeat;
    case int(Wrap::ClampToEdge): return Wrap::ClampToEdge;
    case int(Wrap::MirroredRepeat): return Wrap::MirroredRepeat;
    default: c.fail(path, "unknown wrap mode " + std::to_string(value));
  }
}

// glTF's sampler filters (absent: -1) into the reference: magFilter NEAREST 9728 or LINEAR 9729;
// minFilter those two (no mipmaps) or 9984–9987, {NEAREST, LINEAR}_MIPMAP_{NEAREST, LINEAR}.
// Without a minFilter, footprints pick the level and texels are blended across two (9987).
void applyFilters(const Context& c, const tinygltf::Sampler& sm, const std::string& sp,
                  TextureRef& ref) {
  constexpr int kNearest = 9728, kLinear = 9729;
  if (sm.magFilter == kNearest)
    ref.magFilter = TexelFilter::Nearest;
  else if (sm.magFilter != kLinear && sm.magFilter != -1)
    c.fail(sp + ".magFilter", "unknown filter " + std::to_string(sm.magFilter));
  switch (sm.minFilter) {
    case -1: break;
    case kNearest: ref.minFilter = TexelFilter::Nearest; [[fallthrough]];
    case kLinear: ref.mipFilter = MipFilter::None; break;
    case 9984: ref.minFilter = TexelFilter::Nearest; [[fallthrough]];
    case 9985: ref.mipFilter = MipFilter::Nearest; break;
    case 9986: ref.minFilter = TexelFilter::Nearest; break;
    case 9987: break;
    default: c.fail(sp + ".minFilter", "unknown filter " + std::to_string(sm.minFilter));
  }
}

double numberOr(const tinygltf::Value& object, const char* key, double fallback, const Context& c,
                const std::string& path) {
  if (!object.IsObject() || !object.Has(key)) return fallback;
  const tinygltf::Value& v = object.Get(key);
  if (!v.IsNumber()) c.fail(path + "." + key, "must be a number");
  const double x = v.GetNumberAsDouble();
  if (!std::isfinite(x)) c.fail(path + "." + key, "non-finite value");
  return x;
}

glm::dvec2 pairOr(const tinygltf::Value& object, const char* key, glm::dvec2 fallback,
                  const Context& c, const std::string& path) {
  if (!object.IsObject() || !object.Has(key)) return fallback;
  const tinygltf::Value& v = object.Get(key);
  if (!v.IsArray() || v.ArrayLen() != 2 || !v.Get(0).IsNumber() || !v.Get(1).IsNumber())
    c.fail(path + "." + key, "must be an array of 2 numbers");
  const glm::dvec2 out(v.Get(0).GetNumberAsDouble(), v.Get(1).GetNumberAsDouble());
  if (!std::isfinite(out.x) || !std::isfinite(out.y)) c.fail(path + "." + key, "non-finite value");
  return out;
}

// KHR_texture_transform (at `ep`) applied to ref: its matrix and texture-coordinate set.
void applyTextureTransform(const Context& c, const tinygltf::Value& ext, const std::string& ep,
                           TextureRef& ref) {
  const glm::dvec2 offset = pairOr(ext, "offset", {0.0, 0.0}, c, ep);
  const glm::dvec2 scale = pairOr(ext, "scale", {1.0, 1.0}, c, ep);
  const double rotation = numberOr(ext, "rotation", 0.0, c, ep);
  const double tc = numberOr(ext, "texCoord", double(ref.texCoord), c, ep);
  if (tc != 0.0 && tc != 1.0) c.fail(ep + ".texCoord", "only TEXCOORD_0 and _1 are supported");
  ref.texCoord = uint8_t(tc);
  // uv' = T · R · S · (u, v, 1). R's columns are (cos, −sin) and (sin, cos): the rotation is
  // counter-clockwise as seen in the image, whose v axis points down. (The spec's GLSL reads
  // the other way as printed; the TextureTransformTest sample shows its green marker this way.)
  const double cr = std::cos(rotation), sr = std::sin(rotation);
  glm::dmat3 tr(1.0), rot(1.0), sc(1.0);
  tr[2] = glm::dvec3(offset, 1.0);
  rot[0] = glm::dvec3(cr, -sr, 0.0);
  rot[1] = glm::dvec3(sr, cr, 0.0);
  sc[0][0] = scale.x;
  sc[1][1] = scale.y;
  ref.uvTransform = glm::mat3(tr * rot * sc);
}

// The image a texture shows, and the path of the member naming it: EXT_texture_webp's source when
// the texture has one (the extension's image is meant to be used by readers that support it, its
// `source` being a fallback), else `source`; -1 when neither names an image.
std::pair<int, std::string> textureSource(const Context& c, const tinygltf::Texture& t,
                                          const std::string& tp) {
  const auto webp = t.extensions.find("EXT_texture_webp");
  if (webp == t.extensions.end() || !webp->second.IsObject() || !webp->second.Has("source"))
    return {t.source, tp + ".source"};
  const std::string path = tp + ".extensions.EXT_texture_webp.source";
  const tinygltf::Value& v = webp->second.Get("source");
  if (!v.IsInt() || v.GetNumberAsInt() < 0) c.fail(path, "must be an image index");
  return {v.GetNumberAsInt(), path};
}

// A material's textureInfo as a TextureRef whose `image` is the glTF image index (remapped to
// Scene::images once the images are decoded); an invalid ref when the info names no texture or
// the texture no image we can read.
// Info: tinygltf's TextureInfo, NormalTextureInfo or OcclusionTextureInfo.
template <class Info>
TextureRef textureRef(const Context& c, const Info& info, const std::string& path) {
  TextureRef ref;
  if (info.index < 0) return ref;
  const auto& m = c.model;
  if (size_t(info.index) >= m.textures.size())
    c.fail(path + ".index", "texture " + std::to_string(info.index) + " does not exist (" +
                                std::to_string(m.textures.size()) + " textures)");
  const tinygltf::Texture& t = m.textures[size_t(info.index)];
  const std::string tp = idx("textures", size_t(info.index));
  const auto [source, sourcePath] = textureSource(c, t, tp);
  if (source < 0) {
    c.warn(tp +
           ": no source image we can read (PNG and JPEG through `source`, WebP through "
           "EXT_texture_webp); untextured");
    return ref;
  }
  if (size_t(source) >= m.images.size())
    c.fail(sourcePath, "image " + std::to_string(source) + " does not exist (" +
                           std::to_string(m.images.size()) + " images)");
  if (t.sampler >= 0) {
    if (size_t(t.sampler) >= m.samplers.size())
      c.fail(tp + ".sampler", "sampler " + std::to_string(t.sampler) + " does not exist");
    const tinygltf::Sampler& sm = m.samplers[size_t(t.sampler)];
    ref.wrapS = wrapMode(c, sm.wrapS, idx("samplers", size_t(t.sampler)) + ".wrapS");
    ref.wrapT = wrapMode(c, sm.wrapT, idx("samplers", size_t(t.sampler)) + ".wrapT");
    applyFilters(c, sm, idx("samplers", size_t(t.sampler)), ref);
  }
  if (info.texCoord < 0 || info.texCoord > 1)
    c.fail(path + ".texCoord", "only TEXCOORD_0 and _1 are supported");
  ref.texCoord = uint8_t(info.texCoord);
  if (const auto e = info.extensions.find("KHR_texture_transform"); e != info.extensions.end())
    applyTextureTransform(c, e->second, path + ".extensions.KHR_texture_transform", ref);
  ref.image = source;
  return ref;
}

// KHR_materials_volume (at `ep`): Beer–Lambert absorption inside, attenuationColor (each channel
// in [0, 1], default 1) over attenuationDistance (> 0, default +∞: none). thicknessFactor and
// thicknessTexture are not read: they give rasterisers the distance a ray tracer measures in
// the geometry (the thin-walled approximation).
void applyVolume(const Context& c, const tinygltf::Value& ext, const std::string& ep, Material& m) {
  if (ext.IsObject() && ext.Has("attenuationColor")) {
    const tinygltf::Value& v = ext.Get("attenuationColor");
    const std::string path = ep + ".attenuationColor";
    if (!v.IsArray() || v.ArrayLen() != 3) c.fail(path, "must be an array of 3 numbers");
    for (int i = 0; i < 3; ++i) {
      if (!v.Get(i).IsNumber()) c.fail(path, "must be an array of 3 numbers");
      const double x = v.Get(i).GetNumberAsDouble();
      if (!(x >= 0.0 && x <= 1.0))
        c.fail(path + "[" + std::to_string(i) + "]", "must be in [0, 1]");
      m.attenuationColor[i] = float(x);
    }
  }
  const double distance =
      numberOr(ext, "attenuationDistance", std::numeric_limits<double>::infinity(), c, ep);
  if (!(distance > 0.0)) c.fail(ep + ".attenuationDistance", "must be > 0 (absent: no absorption)");
  m.attenuationDistance = float(distance);
}

// alphaMode (at material path mp) and its cutoff.
void applyAlphaMode(const Context& c, const tinygltf::Material& gm, const std::string& mp,
                    Material& m) {
  if (gm.alphaMode == "BLEND") {
    m.alphaMode = AlphaMode::Blend;  // applied per hit: see surface_material.h
    m.ior = 1.0f;
  } else if (gm.alphaMode == "MASK") {
    m.alphaMode = AlphaMode::Mask;
    const double cutoff = gm.alphaCutoff;
    if (!std::isfinite(cutoff) || cutoff < 0.0)
      c.fail(mp + ".alphaCutoff", "must be a non-negative number");
    m.alphaCutoff = float(cutoff);
  } else if (gm.alphaMode != "OPAQUE" && !gm.alphaMode.empty()) {
    c.fail(mp + ".alphaMode", "unknown mode \"" + gm.alphaMode + "\"");
  }
}

Material convertMaterial(const Context& c, const tinygltf::Material& gm, size_t index) {
  const auto& pbr = gm.pbrMetallicRoughness;
  const Color base = colorOr(pbr.baseColorFactor, Color(1.0f));
  const float alpha = pbr.baseColorFactor.size() == 4 && std::isfinite(pbr.baseColorFactor[3])
                          ? std::clamp(float(pbr.baseColorFactor[3]), 0.0f, 1.0f)
                          : 1.0f;
  const float metal =
      std::isfinite(pbr.metallicFactor) ? std::clamp(float(pbr.metallicFactor), 0.0f, 1.0f) : 1.0f;
  const double rough =
      std::isfinite(pbr.roughnessFactor) ? std::clamp(pbr.roughnessFactor, 0.0, 1.0) : 1.0;
  auto ext = [&](const char* name) -> const tinygltf::Value* {
    const auto it = gm.extensions.find(name);
    return it == gm.extensions.end() ? nullptr : &it->second;
  };
  float transmission = 0.0f;
  if (const auto* t = ext("KHR_materials_transmission"))
    transmission = std::clamp(positiveOr(*t, "transmissionFactor", 0.0f), 0.0f, 1.0f);

  Material m;
  m.diffuse = base * (1.0f - metal) * (1.0f - transmission);
  m.specular = 0.04f * (1.0f - metal) + metal * base;
  m.reflect = metal * base;
  m.shininess =
      float(std::clamp(2.0 / std::max(rough * rough * rough * rough, 1e-4) - 2.0, 1.0, 1e4));
  float strength = 1.0f;
  if (const auto* e = ext("KHR_materials_emissive_strength"))
    strength = positiveOr(*e, "emissiveStrength", 1.0f);
  m.emission = colorOr(gm.emissiveFactor, Color(0.0f)) * strength;
  m.transmit = Color(transmission);
  m.ior = 1.5f;
  if (const auto* i = ext("KHR_materials_ior")) {
    const float ior = positiveOr(*i, "ior", 1.5f);
    // 0 (= no refraction in the extension) and below 1 unsupported
    m.ior = ior >= 1.0f ? ior : 1.5f;
  }
  const std::string mp = idx("materials", index);
  m.diffuseTexture =
      textureRef(c, pbr.baseColorTexture, mp + ".pbrMetallicRoughness.baseColorTexture");
  m.emissionTexture = textureRef(c, gm.emissiveTexture, mp + ".emissiveTexture");
  // The factors a metallic-roughness texture scales, for the rule applied per hit.
  m.baseColorFactor = base;
  m.metallicFactor = metal;
  m.roughnessFactor = float(rough);
  m.transmissionFactor = transmission;
  m.metallicRoughnessTexture = textureRef(c, pbr.metallicRoughnessTexture,
                                          mp + ".pbrMetallicRoughness.metallicRoughnessTexture");
  m.normalTexture = textureRef(c, gm.normalTexture, mp + ".normalTexture");
  m.normalScale = std::isfinite(gm.normalTexture.scale) ? float(gm.normalTexture.scale) : 1.0f;
  m.occlusionTexture = textureRef(c, gm.occlusionTexture, mp + ".occlusionTexture");
  m.occlusionStrength = std::isfinite(gm.occlusionTexture.strength)
                            ? std::clamp(float(gm.occlusionTexture.strength), 0.0f, 1.0f)
                            : 1.0f;
  if (ext("KHR_materials_unlit")) {
    m.emission = base;
    m.emissionTexture = m.diffuseTexture;
    m.unlit = true;
    m.diffuse = m.specular = m.reflect = m.transmit = Color(0.0f);
    m.metallicRoughnessTexture = m.normalTexture = m.occlusionTexture = TextureRef{};
  }
  if (const auto* v = ext("KHR_materials_volume"))
    applyVolume(c, *v, mp + ".extensions.KHR_materials_volume", m);
  m.alpha = alpha;
  applyAlphaMode(c, gm, mp, m);
  return m;
}

Material defaultGltfMaterial() {
  Material m;  // baseColor 1, metallic 1, roughness 1 through the material rule
  m.diffuse = Color(0.0f);
  m.specular = Color(1.0f);
  m.reflect = Color(1.0f);
  m.shininess = 1.0f;
  return m;
}

// glTF image `index`'s encoded bytes: its bufferView's (checked), or what parseGltf kept.
std::span<const unsigned char> encodedBytes(const Context& c, int index,
                                            const std::map<int, FileBytes>& encoded) {
  const tinygltf::Image& gi = c.model.images[size_t(index)];
  std::span<const unsigned char> data;
  if (gi.bufferView >= 0) {
    const size_t view = size_t(gi.bufferView);
    const size_t length =
        view < c.model.bufferViews.size() ? c.model.bufferViews[view].byteLength : 0;
    const ByteRange r =
        checkedRange(c, idx("images", size_t(index)), gi.bufferView, 0, length, 1, 1);
    data = {r.data, length};
  } else if (const auto bytes = encoded.find(index); bytes != encoded.end()) {
    data = *bytes->second;
  }
  return data;
}

// glTF image `index` decoded (an sRGB colour texture, or linear data), or an InputError naming it.
TextureImage decodeTexture(const Context& c, int index, const std::map<int, FileBytes>& encoded,
                           bool srgb) {
  const tinygltf::Image& gi = c.model.images[size_t(index)];
  const std::string ip = idx("images", size_t(index));
  const std::span<const unsigned char> data = encodedBytes(c, index, encoded);
  if (data.empty()) c.fail(ip, "no image data");
  // glTF's two image formats and EXT_texture_webp's, by their signatures: no other decoder sees a
  // model's bytes.
  const bool png = data.size() >= 8 && std::memcmp(data.data(), "\x89PNG\r\n\x1a\n", 8) == 0;
  const bool jpeg = data.size() >= 3 && data[0] == 0xFF && data[1] == 0xD8 && data[2] == 0xFF;
  const bool webp = data.size() >= 12 && std::memcmp(data.data(), "RIFF", 4) == 0 &&
                    std::memcmp(data.data() + 8, "WEBP", 4) == 0;
  if (!png && !jpeg && !webp)
    c.fail(ip, "not a PNG, JPEG or WebP image (glTF's two image formats and EXT_texture_webp's)");
  std::string error;
  const std::string hint = imageFormatHint(gi.mimeType, gi.uri);
  std::optional<TextureImage> image = decodeImage(data, hint, srgb, error);
  if (!image)
    c.fail(ip,
           "cannot decode" +
               (gi.uri.empty() || gi.uri.rfind("data:", 0) == 0 ? std::string() : " " + gi.uri) +
               ": " + error);
  return std::move(*image);
}

}  // namespace

Color colorOr(const std::vector<double>& v, Color fallback) {
  if (v.size() < 3) return fallback;
  Color out;
  for (int k = 0; k < 3; ++k) {
    const double x = v[size_t(k)];
    out[k] = std::isfinite(x) && x >= 0.0 ? float(std::min(x, 3.4e38)) : fallback[k];
  }
  return out;
}

void addMaterials(const Context& c, Scene& scene) {
  scene.materials.push_back(defaultGltfMaterial());
  scene.materialNames.push_back("glTF default");
  for (size_t i = 0; i < c.model.materials.size(); ++i) {
    scene.materials.push_back(convertMaterial(c, c.model.materials[i], i));
    scene.materialNames.push_back(c.model.materials[i].name.empty() ? idx("materials", i)
                                                                    : c.model.materials[i].name);
  }
}

void decodeUsedTextures(const Context& c, std::map<int, FileBytes>& encoded, Scene& scene) {
  // Base colour and emissive textures hold sRGB colours; normal, occlusion and metallic-roughness
  // ones linear data. An image used both ways is decoded once each way. Scenes without textures
  // never load the decoder.
  std::vector<bool> used(scene.materials.size(), false);
  for (const TriangleMesh& m : scene.meshes) used[m.material] = true;
  std::map<std::pair<int, bool>, int32_t> decoded;  // (glTF image, sRGB) → Scene::images
  std::map<int, int> usesLeft;                      // glTF image → references not yet decoded
  for (size_t mi = 0; mi < scene.materials.size(); ++mi)
    for (TextureRef* ref : scene.materials[mi].textureRefs())
      if (ref->valid() && used[mi]) ++usesLeft[ref->image];
  for (size_t mi = 0; mi < scene.materials.size(); ++mi) {
    const auto refs = scene.materials[mi].textureRefs();
    for (size_t k = 0; k < refs.size(); ++k) {
      TextureRef* ref = refs[k];
      const bool srgb = k < Material::kColourTextures;
      if (!ref->valid()) continue;
      if (!used[mi]) {
        ref->image = -1;
        continue;
      }
      const int source = ref->image;
      auto it = decoded.find({source, srgb});
      if (it == decoded.end()) {
        TextureImage image = decodeTexture(c, source, encoded, srgb);
        it = decoded.emplace(std::pair{source, srgb}, int32_t(scene.images.size())).first;
        scene.images.push_back(std::move(image));
      }
      if (--usesLeft[source] == 0) encoded.erase(source);
      ref->image = it->second;
    }
  }
}

}  // namespace rt::gltf
