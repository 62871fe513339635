genzi_module(views
  SOURCES
    options.cpp candidates.cpp visibility.cpp select.cpp views_json.cpp
  DEPS
    genzi_geometry genzi_scene nlohmann_json::nlohmann_json
)
