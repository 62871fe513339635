# genzi_body: two blocks of sources, one per part; each part edits only its own block.

# --- SMPL-X body model: loader, LBS, rotations, export ---
set(GENZI_BODY_SOURCES
  vertex_joints.cpp
)
set(GENZI_BODY_TORCH_SOURCES
  rotations.cpp kinematic_chain.cpp skinning_weights.cpp lbs.cpp model_data.cpp body_model.cpp export.cpp
)
# --- end SMPL-X body model ---

# --- stand-in body generator ---
list(APPEND GENZI_BODY_SOURCES
  standin.cpp standin_skeleton.cpp standin_shape.cpp standin_mesher.cpp standin_decimate.cpp
  standin_surface.cpp standin_skinning.cpp standin_regressor.cpp standin_blendshapes.cpp
  standin_landmarks.cpp standin_hands.cpp standin_refine.cpp standin_vertex_order.cpp
)
# --- end stand-in body generator ---

# --- VPoser, keypoint tables, priors, initial values ---
list(APPEND GENZI_BODY_SOURCES
  torch_pickle.cpp numpy_random.cpp keypoint_tables.cpp pose_space.cpp
)
list(APPEND GENZI_BODY_TORCH_SOURCES
  torch_checkpoint.cpp vposer.cpp priors.cpp robust.cpp initial_state.cpp
)
# --- end VPoser, keypoint tables, priors, initial values ---

genzi_module(body
  SOURCES ${GENZI_BODY_SOURCES}
  TORCH_SOURCES ${GENZI_BODY_TORCH_SOURCES}
  DEPS genzi_core
)
