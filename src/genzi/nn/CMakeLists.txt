# genzi_nn: the neural runtime (diffusers / transformers model folders, their networks and schedulers).
# Blocks of sources, one per part; each part edits only its own block.

# --- model folders, weights, layers, attention ---
set(GENZI_NN_SOURCES
  json_config.cpp model_folder.cpp
)
set(GENZI_NN_TORCH_SOURCES
  weights.cpp layers.cpp winograd_conv.cpp attention.cpp resnet_block.cpp device_dtype.cpp
)
# libgomp, torch's own OpenMP runtime: attention runs its row blocks on the intra-op threads and keeps each thread's
# BLAS calls single-threaded (OpenBLAS reads omp_get_max_threads()). Found as a file and linked only: compiling with
# -fopenmp would set _OPENMP and make every source miss the torch precompiled header, and FindOpenMP fails under
# the fuzzing build's clang, which has no OpenMP of its own.
find_library(GENZI_GOMP_LIBRARY NAMES gomp libgomp.so.1 REQUIRED)
set(GENZI_NN_DEPS genzi_core "$<LINK_ONLY:${GENZI_GOMP_LIBRARY}>")
# --- end model folders, weights, layers, attention ---

# --- Hugging Face cache ---
# Repository ids as model flags, found offline in the local cache (no torch).
list(APPEND GENZI_NN_SOURCES hf_cache.cpp)
# --- end Hugging Face cache ---

# --- CLIP tokenizer ---
# ICU: Unicode categories (\p{L}, \p{N}), NFC and full lower-casing, which std::regex lacks.
find_package(ICU COMPONENTS uc i18n REQUIRED)
list(APPEND GENZI_NN_SOURCES clip_tokenizer.cpp)
list(APPEND GENZI_NN_DEPS ICU::uc ICU::i18n)
# --- end CLIP tokenizer ---

# --- schedulers ---
list(APPEND GENZI_NN_SOURCES scheduler_config.cpp timestep_spacing.cpp)
list(APPEND GENZI_NN_TORCH_SOURCES scheduler.cpp dpm_solver_scheduler.cpp ddim_scheduler.cpp)
# --- end schedulers ---

# --- CLIP text and vision ---
list(APPEND GENZI_NN_TORCH_SOURCES
  clip_encoder.cpp clip_text_model.cpp clip_vision_model.cpp clip_model.cpp clip_image_processor.cpp clip_scorer.cpp
)
# --- end CLIP text and vision ---

# --- UNet ---
list(APPEND GENZI_NN_TORCH_SOURCES transformer_2d.cpp unet_2d_condition.cpp)
# --- end UNet ---

# --- VAE ---
list(APPEND GENZI_NN_TORCH_SOURCES autoencoder_kl.cpp)
# --- end VAE ---

# --- model check ---
list(APPEND GENZI_NN_TORCH_SOURCES model_check.cpp)
# --- end model check ---

# --- inpainting pipeline ---
list(APPEND GENZI_NN_TORCH_SOURCES sd_inpaint_pipeline.cpp)
# --- end inpainting pipeline ---

# --- ViTPose ---
list(APPEND GENZI_NN_TORCH_SOURCES vitpose_config.cpp vitpose_backbone.cpp vitpose.cpp)
# --- end ViTPose ---

genzi_module(nn
  SOURCES ${GENZI_NN_SOURCES}
  TORCH_SOURCES ${GENZI_NN_TORCH_SOURCES}
  DEPS ${GENZI_NN_DEPS}
)
