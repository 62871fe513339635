# The CLI: subcommands in cmd_*.cpp, each registered from main.cpp (declarations in commands.h).
add_library(genzi_cli STATIC cli_common.cpp)
target_link_libraries(genzi_cli PUBLIC genzi_core CLI11::CLI11)
target_include_directories(genzi_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

add_executable(genzi main.cpp)
target_link_libraries(genzi PRIVATE genzi_cli)
