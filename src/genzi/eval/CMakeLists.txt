# genzi_eval: evaluation metrics (reference-spec §8.3): physical plausibility, pose errors, ROC AUC.
set(GENZI_EVAL_SOURCES
  physical.cpp pose_error.cpp roc.cpp
)
set(GENZI_EVAL_TORCH_SOURCES
)

genzi_module(eval
  SOURCES ${GENZI_EVAL_SOURCES}
  TORCH_SOURCES ${GENZI_EVAL_TORCH_SOURCES}
  DEPS genzi_scene
)
