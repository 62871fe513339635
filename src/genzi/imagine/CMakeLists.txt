# genzi_imagine: hypothesis sources (template mode now; diffusion inpainting in a later issue). Blocks per part.

# --- interaction templates ---
set(GENZI_IMAGINE_SOURCES interaction_templates.cpp)
# --- end interaction templates ---

# --- template source ---
set(GENZI_IMAGINE_TORCH_SOURCES template_source.cpp)
list(APPEND GENZI_IMAGINE_SOURCES ascent_direction.cpp)
# --- end template source ---

# --- diffusion inpainting ---
list(APPEND GENZI_IMAGINE_TORCH_SOURCES dynamic_mask.cpp dynamic_mask_observer.cpp inpaint_masks.cpp diffusion_inpainter.cpp diffusion_source.cpp)
# --- end diffusion inpainting ---

genzi_module(imagine
  SOURCES ${GENZI_IMAGINE_SOURCES}
  TORCH_SOURCES ${GENZI_IMAGINE_TORCH_SOURCES}
  DEPS genzi_lift genzi_render genzi_body genzi_scene genzi_views genzi_nn
)
