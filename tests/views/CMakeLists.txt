genzi_test(views
  SOURCES
    procedural_scene.cpp local_patch_test.cpp candidates_test.cpp select_test.cpp views_json_test.cpp
    views_command_test.cpp
  DEPS
    genzi_render genzi_commands
)
