# genzi_nn: the neural runtime (diffusers / transformers model folders, their networks and schedulers).
# Blocks of sources, one per part; each part edits only its own block.

# --- model folders, weights, layers, attention ---
set(GENZI_NN_SOURCES
  json_config.cpp model_folder.cpp
)
set(GENZI_NN_TORCH_SOURCES
  weights.cpp layers.cpp attention.cpp resnet_block.cpp
)
set(GENZI_NN_DEPS genzi_core)
# --- end model folders, weights, layers, attention ---

# --- CLIP tokenizer ---
# --- end CLIP tokenizer ---

# --- schedulers ---
# --- end schedulers ---

# --- CLIP text and vision ---
# --- end CLIP text and vision ---

# --- UNet ---
# --- end UNet ---

# --- VAE ---
# --- end VAE ---

genzi_module(nn
  SOURCES ${GENZI_NN_SOURCES}
  TORCH_SOURCES ${GENZI_NN_TORCH_SOURCES}
  DEPS ${GENZI_NN_DEPS}
)
