#include "scene_writers.h"

#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include "genzi/core/atomic_file.h"
#include "genzi/scene/closest_point_triangle.h"

namespace genzi::test {
namespace {

template <class T>
void append(std::string& buffer, std::initializer_list<T> values) {
  for (T v : values) buffer.append(reinterpret_cast<const char*>(&v), sizeof v);
}

}  // namespace

std::string base64(std::string_view bytes) {
  static constexpr char alphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    const std::size_t n = std::min<std::size_t>(3, bytes.size() - i);
    std::uint32_t chunk = 0;
    for (std::size_t k = 0; k < 3; ++k)
      chunk = (chunk << 8) | (k < n ? static_cast<unsigned char>(bytes[i + k]) : 0u);
    for (std::size_t k = 0; k < 4; ++k) out += k <= n ? alphabet[(chunk >> (18 - 6 * k)) & 63] : '=';
  }
  return out;
}

std::string png_bytes(const Image8& image, const std::filesystem::path& scratch) {
  const auto path = scratch / "encoded.png";
  write_image(path, image);
  return read_file(path);
}

void write_text(const std::filesystem::path& path, std::string_view text) { write_file_atomically(path, text); }

Image8 checker_texture() {
  Image8 out(2, 2, 4);
  const std::uint8_t texels[4][4] = {{255, 0, 0, 255}, {0, 255, 0, 255}, {0, 0, 255, 255}, {10, 20, 30, 128}};
  for (int i = 0; i < 4; ++i)
    for (int c = 0; c < 4; ++c) out.at(i % 2, i / 2, c) = texels[i][c];
  return out;
}

std::string embedded_gltf(const std::filesystem::path& scratch) {
  std::string buffer;
  append<float>(buffer, {0, 0, 0, 1, 0, 0, 0, 1, 0});           // POSITION, offset 0, 36 bytes
  append<float>(buffer, {0, 0, 1, 0, 0, 1});                    // TEXCOORD_0, offset 36, 24 bytes
  append<float>(buffer, {1, 0, 0, 1, 0, 1, 0, 1, 0, 0, 1, 1});  // COLOR_0, offset 60, 48 bytes
  append<std::uint16_t>(buffer, {0, 1, 2, 0});                  // indices, offset 108, 6 bytes + padding
  const std::string png = png_bytes(checker_texture(), scratch);
  return R"({
  "asset": {"version": "2.0"},
  "scene": 0,
  "scenes": [{"nodes": [0, 1]}],
  "nodes": [
    {"mesh": 0, "translation": [1, 2, 3], "scale": [2, 2, 2]},
    {"mesh": 0, "scale": [-1, 1, 1]}
  ],
  "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "TEXCOORD_0": 1, "COLOR_0": 2}, "indices": 3,
                              "material": 0}]}],
  "materials": [{"name": "painted", "doubleSided": false,
                 "pbrMetallicRoughness": {"baseColorFactor": [0.5, 0.25, 1, 0.8], "baseColorTexture": {"index": 0}}}],
  "textures": [{"source": 0}],
  "images": [{"uri": "data:image/png;base64,)" +
         base64(png) + R"("}],
  "buffers": [{"byteLength": 116, "uri": "data:application/octet-stream;base64,)" +
         base64(buffer) + R"("}],
  "bufferViews": [
    {"buffer": 0, "byteOffset": 0, "byteLength": 36},
    {"buffer": 0, "byteOffset": 36, "byteLength": 24},
    {"buffer": 0, "byteOffset": 60, "byteLength": 48},
    {"buffer": 0, "byteOffset": 108, "byteLength": 6}
  ],
  "accessors": [
    {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]},
    {"bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC2"},
    {"bufferView": 2, "componentType": 5126, "count": 3, "type": "VEC4"},
    {"bufferView": 3, "componentType": 5123, "count": 3, "type": "SCALAR"}
  ]
})";
}

std::string ascii_fbx_box(double cm_per_unit) {
  return R"(; FBX 7.4.0 project file
FBXHeaderExtension:  {
	FBXHeaderVersion: 1003
	FBXVersion: 7400
}
GlobalSettings:  {
	Version: 1000
	Properties70:  {
		P: "UpAxis", "int", "Integer", "",2
		P: "UpAxisSign", "int", "Integer", "",1
		P: "FrontAxis", "int", "Integer", "",1
		P: "FrontAxisSign", "int", "Integer", "",-1
		P: "CoordAxis", "int", "Integer", "",0
		P: "CoordAxisSign", "int", "Integer", "",1
		P: "UnitScaleFactor", "double", "Number", "",)" +
         std::to_string(cm_per_unit) + R"(
	}
}
Objects:  {
	Geometry: 100, "Geometry::Box", "Mesh" {
		Vertices: *24 {
			a: 0,0,0,100,0,0,100,100,0,0,100,0,0,0,45,100,0,45,100,100,45,0,100,45
		}
		PolygonVertexIndex: *24 {
			a: 0,3,2,-2,4,5,6,-8,0,1,5,-5,1,2,6,-6,2,3,7,-7,3,0,4,-8
		}
		GeometryVersion: 124
		LayerElementMaterial: 0 {
			Version: 101
			Name: ""
			MappingInformationType: "AllSame"
			ReferenceInformationType: "IndexToDirect"
			Materials: *1 {
				a: 0
			}
		}
		Layer: 0 {
			Version: 100
			LayerElement:  {
				Type: "LayerElementMaterial"
				TypedIndex: 0
			}
		}
	}
	Model: 200, "Model::Box", "Mesh" {
		Version: 232
		Properties70:  {
		}
		Shading: T
		Culling: "CullingOff"
	}
	Material: 300, "Material::Red", "" {
		Version: 102
		ShadingModel: "phong"
		MultiLayer: 0
		Properties70:  {
			P: "DiffuseColor", "Color", "", "A",1,0,0
		}
	}
}
Connections:  {
	C: "OO",100,200
	C: "OO",300,200
	C: "OO",200,0
}
)";
}

double distance_to_surface(const scene::TriangleMesh& mesh, const Eigen::Vector3d& point) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& f : mesh.faces) {
    const Eigen::Vector3f q = scene::closest_point_on_triangle(point.cast<float>(), mesh.positions[f[0]],
                                                               mesh.positions[f[1]], mesh.positions[f[2]]);
    best = std::min(best, (q.cast<double>() - point).norm());
  }
  return best;
}

}  // namespace genzi::test
