#pragma once
// The PROX scene-SDF format (reference-spec §7.1), read and written:
//   <name>.json      {"dim": D, "min": [x, y, z], "max": [x, y, z]}
//   <name>_sdf.npy   float32, shape (D, D, D), C order, indexed [ix][iy][iz]
// genzi grids may have a different node count per axis; those are written with "dim": [dx, dy, dz] and an npy of
// shape (dx, dy, dz). Readers accept both forms (and a flat npy of the right size, as PROX reshapes on load).
// Other keys (POSA's "badding_val", "bbox") are ignored.
#include <filesystem>
#include <string>

#include "genzi/scene/sdf.h"

namespace genzi::scene {

struct ProxReadOptions {
  // true: nodes at min + i * (max - min) / (dim - 1), as GenZI and COINS sample (align_corners = True).
  // false: nodes at cell centres min + (i + 0.5) * (max - min) / dim, as PROX's own fitting code samples
  // (align_corners = False, voxel_size = (max - min) / dim). The grid returned is converted to the first
  // convention (min and max moved half a cell inwards), so sampling it reproduces the chosen reading.
  bool align_corners = true;
};

// Writes dir/<name>_sdf.npy, then dir/<name>.json (each atomically; the json last, since it names the pair).
void write_prox_sdf(const std::filesystem::path& dir, const std::string& name, const SdfGrid& grid);

// Reads <stem>.json and the <stem>_sdf.npy beside it. genzi::Error naming the file and field on anything
// malformed: unreadable or invalid JSON, missing or wrongly sized min/max/dim, a missing npy, a non-float npy,
// or an npy whose shape does not match dim.
SdfGrid read_prox_sdf(const std::filesystem::path& json_path, const ProxReadOptions& options = {});

}  // namespace genzi::scene
