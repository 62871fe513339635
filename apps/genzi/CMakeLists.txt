# The CLI: subcommands in cmd_*.cpp, each registered from main.cpp (declarations in commands.h).
add_library(genzi_cli STATIC cli_common.cpp)
target_link_libraries(genzi_cli PUBLIC genzi_core CLI11::CLI11)
target_include_directories(genzi_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

# The subcommands as one library, compiled once for the executable and for the tests that run them in process
# (each torch command costs ~30 s to compile, twice that under the sanitizers).
add_library(genzi_commands STATIC cmd_scene.cpp cmd_sdf.cpp cmd_views.cpp cmd_body.cpp cmd_fit.cpp cmd_bench.cpp
  cmd_generate.cpp cmd_models.cpp cmd_inpaint.cpp cmd_clip_score.cpp cmd_pose2d.cpp nn_flags.cpp)
target_link_libraries(genzi_commands PUBLIC genzi_cli genzi_scene genzi_views genzi_render genzi_body genzi_lift
  genzi_pipeline genzi_pose2d genzi_imagine genzi_nn)
# Commands that include torch share its precompiled header; list every such source in this one call
# (a second call would take the PCH away from the sources of the first).
genzi_use_torch_pch(genzi_commands SOURCES cmd_body.cpp cmd_fit.cpp cmd_models.cpp cmd_inpaint.cpp cmd_clip_score.cpp
  cmd_pose2d.cpp nn_flags.cpp)

add_executable(genzi main.cpp)
target_link_libraries(genzi PRIVATE genzi_commands)
