# Benchmarks and studies; not part of the test suite.  Build with
#   cmake --build build --target bench
# and see bench/README.md for the commands behind bench/RESULTS.md.
file(GLOB FPEG_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.c)
add_custom_target(bench)
foreach(src ${FPEG_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} EXCLUDE_FROM_ALL ${src})
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR}/src)
  target_compile_options(${name} PRIVATE ${FPEG_WARNINGS} ${FPEG_OPT})
  target_link_libraries(${name} PRIVATE fpeg_lib PkgConfig::GSL)
  add_dependencies(bench ${name})
endforeach()
