cmake_minimum_required(VERSION 3.25)
project(bead VERSION 0.2.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

# ccache where it is installed (Debian's package), so repeated builds are fast.
find_program(BEAD_CCACHE ccache)
if(BEAD_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${BEAD_CCACHE})
endif()

# Warnings are errors for Bead's developers and CI (scripts/ turn BEAD_WERROR on), never for
# someone building a release with another compiler's warnings.
add_compile_options(-Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
# GCC 12 at -O3 (Release) reports -Wrestrict on `"literal" + std::string` inside libstdc++ (GCC
# bug 105329, a false positive fixed in GCC 13): not a warning about Bead's code.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  add_compile_options($<$<CONFIG:Release>:-Wno-restrict>)
endif()
option(BEAD_WERROR "Treat compiler warnings as errors (on in scripts/build and scripts/fuzz)" OFF)
if(BEAD_WERROR)
  add_compile_options(-Werror)
endif()

# Fuzzing (tests/fuzz, docs/fuzzing.md): a clang build in which every library carries libFuzzer's
# coverage instrumentation and AddressSanitizer + UndefinedBehaviorSanitizer (UB aborts).
option(BEAD_FUZZ "Build the libFuzzer targets of tests/fuzz (needs clang)" OFF)
if(BEAD_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "BEAD_FUZZ needs clang (scripts/fuzz sets CXX=clang++-14)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED COMPONENTS system)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(CLI11 2.1 REQUIRED CONFIG)
find_package(Threads REQUIRED)
find_package(OpenSSL REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(ODE REQUIRED IMPORTED_TARGET ode)
pkg_check_modules(SODIUM REQUIRED IMPORTED_TARGET libsodium)

# Every library gets this empty unit too, so a library whose sources are still being written
# configures.
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/bead_empty_unit.cpp "// intentionally empty\n")
set(BEAD_EMPTY_UNIT ${CMAKE_CURRENT_BINARY_DIR}/bead_empty_unit.cpp)

# bead_engine: Eigen, ODE and header-only Boost (Math quadrature).
file(GLOB_RECURSE BEAD_ENGINE_SOURCES CONFIGURE_DEPENDS engine/*.cpp)
add_library(bead_engine STATIC ${BEAD_ENGINE_SOURCES} ${BEAD_EMPTY_UNIT})
target_include_directories(bead_engine PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(bead_engine PUBLIC Eigen3::Eigen Boost::headers PkgConfig::ODE Threads::Threads)

# bead_db: SQLite schema, store, telemetry writer, exports, accounts (libsodium).
file(GLOB_RECURSE BEAD_DB_SOURCES CONFIGURE_DEPENDS db/*.cpp)
add_library(bead_db STATIC ${BEAD_DB_SOURCES} ${BEAD_EMPTY_UNIT})
target_include_directories(bead_db PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(bead_db PUBLIC bead_engine SQLite::SQLite3 nlohmann_json::nlohmann_json
                                     PkgConfig::SODIUM)

# bead_server: Beast HTTP + WebSocket (plain or TLS over OpenSSL), routes, JSON mapping, CLI
# (all but main.cpp).
file(GLOB_RECURSE BEAD_SERVER_SOURCES CONFIGURE_DEPENDS server/*.cpp)
list(FILTER BEAD_SERVER_SOURCES EXCLUDE REGEX ".*/server/cli/main\\.cpp$")
add_library(bead_server STATIC ${BEAD_SERVER_SOURCES} ${BEAD_EMPTY_UNIT})
target_include_directories(bead_server PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(bead_server PUBLIC bead_db bead_engine Boost::system nlohmann_json::nlohmann_json
                                         PkgConfig::SODIUM CLI11::CLI11 Threads::Threads
                                         OpenSSL::SSL OpenSSL::Crypto)
target_compile_definitions(bead_server PUBLIC BOOST_BEAST_USE_STD_STRING_VIEW
                                              BEAD_WEB_ROOT="${CMAKE_CURRENT_SOURCE_DIR}/web")
# A unity build compiles the server's sources in batches: most of a server unit's time is the
# headers it shares with the others (nlohmann/json, Beast, CLI11's validators), paid once a batch.
# scripts/build and scripts/fuzz turn it on; the HTTP and WebSocket sessions stay apart (each is
# a heavy unit on its own).
option(BEAD_UNITY "Compile the server's sources in unity batches (a faster cold build)" OFF)
set_target_properties(bead_server PROPERTIES UNITY_BUILD ${BEAD_UNITY} UNITY_BUILD_BATCH_SIZE 8)
set_source_files_properties(server/http/http_session.cpp server/http/websocket_session.cpp
                            PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
# Only `bead --version` says it, so a new version recompiles one file.
set_source_files_properties(server/cli/cli.cpp PROPERTIES
                            COMPILE_DEFINITIONS BEAD_VERSION="${PROJECT_VERSION}")

# A file of the source tree built into bead_server as `std::string_view bead::server::FUNCTION()`
# (cmake/embed_file.cmake), in a library of its own named LIBRARY.
function(bead_embed_file INPUT FUNCTION LIBRARY)
  set(output ${CMAKE_CURRENT_BINARY_DIR}/generated/${FUNCTION}.cpp)
  add_custom_command(
    OUTPUT ${output}
    COMMAND ${CMAKE_COMMAND} -DINPUT=${CMAKE_CURRENT_SOURCE_DIR}/${INPUT} -DOUTPUT=${output}
            -DFUNCTION=${FUNCTION} -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_file.cmake
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${INPUT} ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_file.cmake
    COMMENT "Embedding ${INPUT}"
    VERBATIM)
  add_library(${LIBRARY} STATIC ${output})
  target_link_libraries(bead_server PUBLIC ${LIBRARY})
endfunction()
# docs/openapi.json, the API's description (GET /api/openapi.json and `bead openapi` serve it
# with the plan schema put in, server/json/openapi_document.cpp).
bead_embed_file(docs/openapi.json openapi_source_text bead_openapi_text)
# presets/shipped.json, the exercise library Bead ships (read-only presets, stored at start:
# server/api/exercise_library.cpp).
bead_embed_file(presets/shipped.json shipped_presets_text bead_presets_text)

add_executable(bead server/cli/main.cpp)
target_link_libraries(bead PRIVATE bead_server)

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
if(BEAD_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
add_subdirectory(packaging)
