add_executable(shade main.cpp)
target_link_libraries(shade PRIVATE shade_core shade_warnings CLI11::CLI11)
