# genzi_pipeline: genzi generate (reference-spec §1.2): the run folder, its steps and resume, ranking, results.
set(GENZI_PIPELINE_SOURCES run_record.cpp ranking.cpp)
set(GENZI_PIPELINE_TORCH_SOURCES run_context.cpp hypothesis_fit.cpp results.cpp run_report.cpp generate.cpp)

genzi_module(pipeline
  SOURCES ${GENZI_PIPELINE_SOURCES}
  TORCH_SOURCES ${GENZI_PIPELINE_TORCH_SOURCES}
  DEPS genzi_pose2d genzi_imagine genzi_nn genzi_export genzi_lift genzi_eval genzi_render genzi_views genzi_scene genzi_body genzi_core
)
