#pragma once
// A random but valid model in the SMPL-X npz layout (55 joints with the real tree, row-stochastic regressor
// and weights, orthonormal hand PCA, landmarks), for tests and the benchmark. Vertices come in blobs around
// plausible joint positions, so poses move them by realistic amounts. Deterministic for a seed.
#include <cstdint>

#include "genzi/core/npy.h"

namespace genzi::test {

struct SyntheticSpec {
  int64_t vertices = 300;
  int64_t faces = 500;
  int64_t shape_components = 20;  // 400 for the v1.1 layout
  bool hands = true;
  bool standin = true;            // marker + genzi_vertex_joint_ids (needed below 10475 vertices)
  std::uint64_t seed = 1;
};

NpzArchive synthetic_model_npz(const SyntheticSpec& spec);

}  // namespace genzi::test
