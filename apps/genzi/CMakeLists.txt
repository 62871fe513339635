add_executable(genzi main.cpp)
target_link_libraries(genzi PRIVATE genzi_core CLI11::CLI11)
