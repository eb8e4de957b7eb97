add_executable(shade main.cpp)
target_link_libraries(shade PRIVATE shade_core shade_warnings CLI11::CLI11)
# Only the libraries a symbol is taken from become dependencies: each costs start-up.
target_link_options(shade PRIVATE -Wl,--as-needed)
