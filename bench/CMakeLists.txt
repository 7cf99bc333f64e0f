# Google Benchmark microbenchmarks: bench/*_bench.cc -> ironkit_bench_<name>.
file(GLOB BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cc)
foreach(src ${BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(ironkit_${name} ${src})
  target_link_libraries(ironkit_${name} PRIVATE ironkit_perception benchmark::benchmark)
endforeach()
