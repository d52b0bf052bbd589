# libFuzzer targets (docs/fuzzing.md). Configured only with -DBEAD_FUZZ=ON, where the root
# CMakeLists.txt builds every library with clang, -fsanitize=fuzzer-no-link,address,undefined;
# scripts/fuzz builds and runs them.

# bead_server without what no target reaches: the command line (server/cli) and the
# socket layer (listener, HTTP and WebSocket sessions, TLS). With the sanitizers these are the
# slowest files to compile (http_session and websocket_session alone take a quarter of the
# whole fuzz build), about 40% of it.
get_target_property(server_sources bead_server SOURCES)
list(FILTER server_sources EXCLUDE REGEX
     "/server/(cli/[a-z_]+|http/(http_server|http_session|listener|websocket_session|tls_context))\\.cpp$")
get_target_property(server_includes bead_server INCLUDE_DIRECTORIES)
get_target_property(server_definitions bead_server COMPILE_DEFINITIONS)
get_target_property(server_libraries bead_server LINK_LIBRARIES)
add_library(bead_server_fuzz STATIC ${server_sources})
# In unity batches like bead_server itself (BEAD_UNITY, on in scripts/fuzz).
set_target_properties(bead_server_fuzz PROPERTIES UNITY_BUILD ${BEAD_UNITY} UNITY_BUILD_BATCH_SIZE 8)
target_include_directories(bead_server_fuzz PUBLIC ${server_includes})
target_compile_definitions(bead_server_fuzz PUBLIC ${server_definitions})
target_link_libraries(bead_server_fuzz PUBLIC ${server_libraries})

function(bead_fuzz_target name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE bead_server_fuzz)
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endfunction()

bead_fuzz_target(plan_fuzz)
bead_fuzz_target(http_request_fuzz)
bead_fuzz_target(ws_message_fuzz)
