find_package(benchmark REQUIRED)
file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
# Not part of `all` (CI and scripts/test do not run them): `scripts/build benchmarks` builds them,
# tests/bench/run_all does so first.
add_custom_target(benchmarks)
foreach(src ${bench_sources})
  get_filename_component(n ${src} NAME_WE)
  add_executable(${n} EXCLUDE_FROM_ALL ${src})
  target_link_libraries(${n} PRIVATE bead_server benchmark::benchmark)
  add_dependencies(benchmarks ${n})
endforeach()
