#include "genzi/lift/synthetic_fullsize.h"

#include <algorithm>
#include <array>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "genzi/body/standin.h"
#include "genzi/core/error.h"

namespace genzi::lift {

namespace {

using Face = std::array<std::int64_t, 3>;

const NdArray& member(const NpzArchive& model, const std::string& key) {
  const auto it = model.find(key);
  require(it != model.end(), "the body model has no array '" + key + "'", {.field = key, .expected = "the SMPL-X npz layout"});
  return it->second;
}

std::uint64_t edge_key(std::int64_t a, std::int64_t b) {
  return (std::uint64_t(std::min(a, b)) << 32) | std::uint64_t(std::max(a, b));
}

struct Split {
  std::int64_t a, b;  // the edge
  std::vector<std::size_t> faces;
};

// One round of splits: the longest edges first, each face touched at most once, landmark faces never.
std::vector<Split> choose_splits(const std::vector<float>& v, const std::vector<Face>& faces,
                                 const std::unordered_set<std::int64_t>& frozen_faces, std::int64_t wanted) {
  std::unordered_map<std::uint64_t, std::vector<std::size_t>> edge_faces;
  for (std::size_t f = 0; f < faces.size(); ++f)
    for (int k = 0; k < 3; ++k) edge_faces[edge_key(faces[f][k], faces[f][(k + 1) % 3])].push_back(f);
  struct Candidate {
    double length2;
    std::uint64_t key;
  };
  std::vector<Candidate> candidates;
  candidates.reserve(edge_faces.size());
  for (const auto& [key, incident] : edge_faces) {
    const bool frozen = std::any_of(incident.begin(), incident.end(),
                                    [&](std::size_t f) { return frozen_faces.count(std::int64_t(f)) > 0; });
    if (frozen) continue;
    const std::int64_t a = std::int64_t(key >> 32), b = std::int64_t(key & 0xffffffffu);
    double length2 = 0;
    for (int d = 0; d < 3; ++d) {
      const double delta = double(v[std::size_t(3 * a + d)]) - double(v[std::size_t(3 * b + d)]);
      length2 += delta * delta;
    }
    candidates.push_back({length2, key});
  }
  // Ties by key, so the result does not depend on the hash map's order.
  std::sort(candidates.begin(), candidates.end(), [](const Candidate& x, const Candidate& y) {
    return x.length2 != y.length2 ? x.length2 > y.length2 : x.key < y.key;
  });
  std::vector<char> touched(faces.size(), 0);
  std::vector<Split> splits;
  for (const Candidate& c : candidates) {
    if (std::int64_t(splits.size()) == wanted) break;
    const std::vector<std::size_t>& incident = edge_faces[c.key];
    if (std::any_of(incident.begin(), incident.end(), [&](std::size_t f) { return touched[f] != 0; })) continue;
    for (std::size_t f : incident) touched[f] = 1;
    splits.push_back({std::int64_t(c.key >> 32), std::int64_t(c.key & 0xffffffffu), incident});
  }
  return splits;
}

// Per-vertex rows of one array (V rows of `width` numbers each), grown by midpoint rows.
struct VertexRows {
  std::string key;
  std::vector<std::int64_t> shape;
  std::int64_t width = 0;
  std::vector<float> values;

  void append_midpoint(std::int64_t a, std::int64_t b) {
    const std::size_t w = std::size_t(width);
    const std::size_t start = values.size();
    values.resize(start + w);
    for (std::size_t k = 0; k < w; ++k)
      values[start + k] = 0.5f * (values[std::size_t(a) * w + k] + values[std::size_t(b) * w + k]);
  }
};

}  // namespace

NpzArchive refine_to_vertex_count(const NpzArchive& model, std::int64_t target_vertices) {
  const NdArray& v_template = member(model, "v_template");
  require(v_template.shape.size() == 2 && v_template.shape[1] == 3, "v_template must be (V, 3)", {.field = "v_template"});
  const std::int64_t num_vertices = v_template.shape[0];
  require(target_vertices >= num_vertices, "the model already has more vertices than asked for",
          {.field = "v_template", .value = std::to_string(num_vertices), .expected = "<= " + std::to_string(target_vertices)});

  std::vector<VertexRows> rows;
  for (const char* key : {"v_template", "shapedirs", "posedirs", "weights"}) {
    const NdArray& array = member(model, key);
    require(!array.shape.empty() && array.shape[0] == num_vertices, std::string(key) + " must have one row per vertex",
            {.field = key, .expected = "first dimension " + std::to_string(num_vertices)});
    rows.push_back({key, array.shape, array.numel() / num_vertices, array.to_floats()});
  }
  const NdArray& face_array = member(model, "f");
  require(face_array.shape.size() == 2 && face_array.shape[1] == 3, "f must be (F, 3)", {.field = "f"});
  const std::vector<std::int64_t> face_ints = face_array.to_ints();
  std::vector<Face> faces(face_ints.size() / 3);
  for (std::size_t f = 0; f < faces.size(); ++f) faces[f] = {face_ints[3 * f], face_ints[3 * f + 1], face_ints[3 * f + 2]};
  const std::vector<std::int64_t> landmark_faces = member(model, "lmk_faces_idx").to_ints();
  const std::unordered_set<std::int64_t> frozen(landmark_faces.begin(), landmark_faces.end());

  std::int64_t vertices = num_vertices;
  while (vertices < target_vertices) {
    const std::vector<Split> splits = choose_splits(rows[0].values, faces, frozen, target_vertices - vertices);
    require(!splits.empty(), "no edge is left to split", {.field = "f", .expected = "a mesh with splittable edges"});
    for (const Split& split : splits) {
      const std::int64_t m = vertices++;
      for (VertexRows& array : rows) array.append_midpoint(split.a, split.b);
      for (std::size_t f : split.faces) {
        Face face = faces[f];
        // Rotate so that the edge is (face[0], face[1]) in the face's own winding.
        while (!((face[0] == split.a || face[0] == split.b) && (face[1] == split.a || face[1] == split.b)))
          face = {face[1], face[2], face[0]};
        faces[f] = {face[0], m, face[2]};
        faces.push_back({m, face[1], face[2]});
      }
    }
  }

  NpzArchive out = model;
  for (VertexRows& array : rows) {
    if (array.key == "weights") {
      const std::size_t w = std::size_t(array.width);
      for (std::size_t v = std::size_t(num_vertices); v < std::size_t(vertices); ++v) {
        float sum = 0.f;
        for (std::size_t k = 0; k < w; ++k) sum += array.values[v * w + k];
        for (std::size_t k = 0; k < w; ++k) array.values[v * w + k] /= sum;
      }
    }
    array.shape[0] = vertices;
    out[array.key] = NdArray::from_floats(array.shape, array.values);
  }
  std::vector<std::int64_t> flat_faces;
  flat_faces.reserve(faces.size() * 3);
  for (const Face& face : faces) flat_faces.insert(flat_faces.end(), face.begin(), face.end());
  out["f"] = NdArray::from_ints({std::int64_t(faces.size()), 3}, flat_faces, face_array.dtype);

  const NdArray& regressor = member(model, "J_regressor");
  require(regressor.shape.size() == 2 && regressor.shape[1] == num_vertices, "J_regressor must be (J, V)",
          {.field = "J_regressor"});
  const std::vector<float> old_regressor = regressor.to_floats();
  const std::size_t joints = std::size_t(regressor.shape[0]);
  std::vector<float> new_regressor(joints * std::size_t(vertices), 0.f);
  for (std::size_t j = 0; j < joints; ++j)
    std::copy_n(old_regressor.begin() + std::ptrdiff_t(j * std::size_t(num_vertices)), num_vertices,
                new_regressor.begin() + std::ptrdiff_t(j * std::size_t(vertices)));
  out["J_regressor"] = NdArray::from_floats({std::int64_t(joints), vertices}, new_regressor);
  return out;
}

NpzArchive make_fullsize_synthetic_model() {
  return refine_to_vertex_count(body::make_standin_model(), kSmplxVertexCount);
}

}  // namespace genzi::lift
