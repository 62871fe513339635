// Materials and base-colour textures from an aiScene.
#include <assimp/material.h>
#include <assimp/scene.h>
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cctype>
#include <map>
#include <optional>

#include "genzi/core/error.h"
#include "genzi/core/log.h"
#include "genzi/scene/assimp_scene.h"

namespace genzi::scene::detail {
namespace {
namespace fs = std::filesystem;

// Textures are RGBA for everyone downstream; grey, grey+alpha and RGB files are expanded.
Image8 to_rgba(Image8 image) {
  if (image.channels == 4) return image;
  Image8 out(image.width, image.height, 4, 255);
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) {
      const int c = image.channels;
      for (int k = 0; k < 3; ++k) out.at(x, y, k) = image.at(x, y, c >= 3 ? k : 0);
      if (c == 2) out.at(x, y, 3) = image.at(x, y, 1);
    }
  return out;
}

Image8 embedded_image(const aiTexture& texture, const std::string& what) {
  if (texture.mHeight == 0)  // compressed (PNG/JPEG bytes), mWidth is the byte count
    return to_rgba(decode_image(reinterpret_cast<const std::uint8_t*>(texture.pcData), texture.mWidth, what));
  Image8 out(int(texture.mWidth), int(texture.mHeight), 4);
  for (unsigned i = 0; i < texture.mWidth * texture.mHeight; ++i) {
    const aiTexel& t = texture.pcData[i];
    out.data[4 * i + 0] = t.r;
    out.data[4 * i + 1] = t.g;
    out.data[4 * i + 2] = t.b;
    out.data[4 * i + 3] = t.a;
  }
  return out;
}

std::string percent_decoded(const std::string& text) {
  std::string out;
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] == '%' && i + 2 < text.size() && std::isxdigit(static_cast<unsigned char>(text[i + 1])) &&
        std::isxdigit(static_cast<unsigned char>(text[i + 2]))) {
      out += static_cast<char>(std::stoi(text.substr(i + 1, 2), nullptr, 16));
      i += 2;
    } else {
      out += text[i];
    }
  }
  return out;
}

// Where an external texture named `reference` in the file may be: as written (relative to the scene's folder),
// URL-decoded (glTF URIs), and by its bare file name beside the scene (exporters often write absolute paths from
// the author's machine, with Windows separators).
std::vector<fs::path> texture_candidates(const std::string& reference, const fs::path& folder) {
  std::string portable = reference;
  for (char& c : portable)
    if (c == '\\') c = '/';
  std::vector<fs::path> out;
  for (const std::string& name : {portable, percent_decoded(portable)}) {
    const fs::path p(name);
    out.push_back(p.is_absolute() ? p : folder / p);
  }
  out.push_back(folder / fs::path(portable).filename());
  return out;
}

class TextureLoader {
 public:
  TextureLoader(const aiScene& scene, const fs::path& scene_path, std::vector<Texture>& textures)
      : scene_(scene), file_(scene_path.string()), folder_(scene_path.parent_path()), textures_(textures) {}

  // Index into textures, or -1 (with a warning) when the texture cannot be had.
  int load(const std::string& reference, const std::string& material) {
    const auto [embedded, embedded_index] = scene_.GetEmbeddedTextureAndIndex(reference.c_str());
    if (embedded != nullptr) {
      const std::string key = fmt::format("*{}", embedded_index);  // operator+ here trips GCC 12 -Wrestrict
      return cached(key, [&] { return embedded_image(*embedded, file_ + " texture " + key); }, key, material);
    }
    if (!reference.empty() && reference[0] == '*') {
      warn(material, fmt::format("refers to embedded texture '{}', which the file does not hold", reference));
      return -1;
    }
    const std::vector<fs::path> candidates = texture_candidates(reference, folder_);
    std::vector<std::string> looked;
    for (const fs::path& candidate : candidates) {
      std::error_code ec;
      if (fs::is_regular_file(candidate, ec))
        return cached(fs::weakly_canonical(candidate).string(), [&] { return to_rgba(read_image(candidate)); },
                      reference, material);
      if (std::find(looked.begin(), looked.end(), candidate.string()) == looked.end())
        looked.push_back(candidate.string());
    }
    warn(material, fmt::format("base colour texture '{}' not found (looked for {})", reference,
                               fmt::join(looked, ", ")));
    return -1;
  }

 private:
  template <class Read>
  int cached(const std::string& key, const Read& read, const std::string& name, const std::string& material) {
    if (const auto it = index_.find(key); it != index_.end()) return it->second;
    int index = -1;
    try {
      textures_.push_back({.name = name, .image = read()});
      index = int(textures_.size()) - 1;
    } catch (const Error& e) {
      warn(material, fmt::format("base colour texture '{}' cannot be read: {}", name, e.what()));
    }
    index_[key] = index;  // a bad texture is reported once, not once per material
    return index;
  }

  void warn(const std::string& material, const std::string& what) const {
    log::warn(fmt::format("{}: material '{}': {}; using its base colour only", file_, material, what));
  }

  const aiScene& scene_;
  std::string file_;
  fs::path folder_;
  std::vector<Texture>& textures_;
  std::map<std::string, int> index_;
};

Eigen::Vector4f base_color(const aiMaterial& material) {
  aiColor4D c(1, 1, 1, 1);
  // glTF's baseColorFactor (Assimp's BASE_COLOR, with alpha); else the diffuse colour with the opacity as alpha.
  if (material.Get(AI_MATKEY_BASE_COLOR, c) == AI_SUCCESS) return {c.r, c.g, c.b, c.a};
  if (material.Get(AI_MATKEY_COLOR_DIFFUSE, c) != AI_SUCCESS) c = aiColor4D(1, 1, 1, 1);
  float opacity = 1;
  if (material.Get(AI_MATKEY_OPACITY, opacity) != AI_SUCCESS) opacity = c.a;
  return {c.r, c.g, c.b, opacity};
}

struct TextureReference {
  std::string path;
  unsigned uv_channel = 0;
  bool transformed = false;
};

std::optional<TextureReference> base_color_texture(const aiMaterial& material) {
  for (const aiTextureType type : {aiTextureType_BASE_COLOR, aiTextureType_DIFFUSE}) {
    if (material.GetTextureCount(type) == 0) continue;
    aiString path;
    unsigned uv_channel = 0;
    if (material.GetTexture(type, 0, &path, nullptr, &uv_channel) != AI_SUCCESS) continue;
    TextureReference out{.path = path.C_Str(), .uv_channel = uv_channel};
    aiUVTransform transform;
    if (material.Get(AI_MATKEY_UVTRANSFORM(type, 0), transform) == AI_SUCCESS)
      out.transformed = transform.mTranslation != aiVector2D(0, 0) || transform.mScaling != aiVector2D(1, 1) ||
                        transform.mRotation != 0;
    return out;
  }
  return std::nullopt;
}

}  // namespace

std::vector<int> convert_materials(const aiScene& scene, const fs::path& scene_path, const std::vector<bool>& used,
                                   FileScene& out) {
  TextureLoader textures(scene, scene_path, out.textures);
  std::vector<int> index(scene.mNumMaterials, -1);
  for (unsigned i = 0; i < scene.mNumMaterials; ++i) {
    if (!used[i]) continue;
    const aiMaterial& source = *scene.mMaterials[i];
    Material material;
    aiString name;
    material.name = source.Get(AI_MATKEY_NAME, name) == AI_SUCCESS && name.length > 0 ? name.C_Str()
                                                                                        : fmt::format("material {}", i);
    material.base_color = base_color(source);
    // glTF states double-sidedness (Assimp always sets TWOSIDED for it); formats without the notion (OBJ, PLY,
    // scans) are shown from both sides, which is how their viewers show them.
    int two_sided = 1;
    if (source.Get(AI_MATKEY_TWOSIDED, two_sided) == AI_SUCCESS) material.double_sided = two_sided != 0;
    unsigned uv_channel = 0;
    if (const auto texture = base_color_texture(source)) {
      uv_channel = texture->uv_channel;
      material.base_color_texture = textures.load(texture->path, material.name);
      if (texture->transformed && material.base_color_texture >= 0)
        log::warn(fmt::format("{}: material '{}': its texture transform (offset/scale/rotation) is ignored",
                              scene_path.string(), material.name));
    }
    index[i] = int(out.materials.size());
    out.materials.push_back(std::move(material));
    out.material_uv_channel.push_back(uv_channel);
  }
  return index;
}

}  // namespace genzi::scene::detail
