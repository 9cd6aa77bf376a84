# cbpgo_tool_flags: the command-line parsing of every tool here (--help shows
# the tool's own flags first); see tool_flags.h.
add_library(cbpgo_tool_flags STATIC tool_flags.cc)
target_compile_options(cbpgo_tool_flags PRIVATE -Wall -Wextra)
target_include_directories(cbpgo_tool_flags PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(cbpgo_tool_flags PUBLIC gflags)

# cbpgo_output_directory: the tools' --output_dir, created if missing; see
# output_directory.h.
add_library(cbpgo_output_directory STATIC output_directory.cc)
target_compile_options(cbpgo_output_directory PRIVATE -Wall -Wextra)
target_include_directories(cbpgo_output_directory PUBLIC ${PROJECT_SOURCE_DIR})
# std::filesystem; clang's default (the sanitizer builds) is C++14.
target_compile_features(cbpgo_output_directory PRIVATE cxx_std_17)
