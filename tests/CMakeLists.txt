find_package(GTest REQUIRED)
include(GoogleTest)

# One unit-test binary per library; the sources mirror the source tree under tests/unit/.
function(bead_unit_tests name dir lib)
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/${dir}/*_test.cpp)
  if(sources)
    add_executable(${name} ${sources} ${CMAKE_CURRENT_SOURCE_DIR}/unit/support/allocation_counter.cpp)
    target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/unit/support)
    target_link_libraries(${name} PRIVATE ${lib} GTest::gtest_main)
    target_compile_definitions(${name} PRIVATE BEAD_FIXTURES="${CMAKE_CURRENT_SOURCE_DIR}/fixtures")
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)
  endif()
endfunction()

bead_unit_tests(bead_engine_tests engine bead_engine)
bead_unit_tests(bead_db_tests db bead_db)
bead_unit_tests(bead_server_tests server bead_server)

# The server's rooms include only the rooms below them (docs/architecture.md).
add_test(NAME lint.server_rooms COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/lint/server_rooms.sh
         ${CMAKE_SOURCE_DIR})
set_tests_properties(lint.server_rooms PROPERTIES LABELS unit)

# The API's description, docs/openapi.json and as served, linted with Redocly CLI (redocly.yaml).
add_test(NAME lint.openapi COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/lint/openapi.sh
         ${CMAKE_SOURCE_DIR} $<TARGET_FILE:bead> ${CMAKE_BINARY_DIR}/openapi)
set_tests_properties(lint.openapi PROPERTIES LABELS lint TIMEOUT 120)

# Integration and browser suites: node:test against the real `bead` binary on a loopback port.
find_program(NODE_EXECUTABLE node REQUIRED)
# The dashboard's pure modules (web/js) have node:test unit tests under tests/unit/web; those
# reading what the server serves (the plan schema) start the real `bead serve`.
file(GLOB web_unit_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/web/*.test.mjs)
foreach(t ${web_unit_tests})
  get_filename_component(n ${t} NAME_WE)
  add_test(NAME unit.web.${n} COMMAND ${NODE_EXECUTABLE} --test ${t})
  set_tests_properties(unit.web.${n} PROPERTIES LABELS unit
                       ENVIRONMENT "BEAD_BIN=$<TARGET_FILE:bead>;BEAD_WEB=${CMAKE_SOURCE_DIR}/web")
endforeach()
file(GLOB integration_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/integration/*.test.mjs)
foreach(t ${integration_tests})
  get_filename_component(n ${t} NAME_WE)
  add_test(NAME integration.${n} COMMAND ${NODE_EXECUTABLE} --test ${t})
  set_tests_properties(integration.${n} PROPERTIES LABELS integration TIMEOUT 600
                       ENVIRONMENT "BEAD_BIN=$<TARGET_FILE:bead>;BEAD_WEB=${CMAKE_SOURCE_DIR}/web")
endforeach()
file(GLOB browser_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/browser/*.test.mjs)
foreach(t ${browser_tests})
  get_filename_component(n ${t} NAME_WE)
  add_test(NAME browser.${n} COMMAND ${NODE_EXECUTABLE} --test ${t})
  set_tests_properties(browser.${n} PROPERTIES LABELS browser TIMEOUT 600 RUN_SERIAL TRUE
                       ENVIRONMENT "BEAD_BIN=$<TARGET_FILE:bead>;BEAD_WEB=${CMAKE_SOURCE_DIR}/web;BEAD_ARTIFACTS=${CMAKE_BINARY_DIR}/artifacts")
endforeach()
# A live session in the browser (BEAD_SOAK_SECONDS, default 60; ten minutes as a benchmark).
set_tests_properties(browser.soak PROPERTIES TIMEOUT 1200)

# The Debian package, built with CPack, unpacked into a throwaway root and run from there.
add_test(NAME package.deb COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/package/deb_test.sh
         ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR})
set_tests_properties(package.deb PROPERTIES LABELS package TIMEOUT 600)

add_subdirectory(bench)
