find_package(CLI11 REQUIRED CONFIG)
find_package(nlohmann_json REQUIRED CONFIG)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(glm REQUIRED CONFIG)

# The subcommands as a library, so tests can drive them without a process.
add_library(uvc_cli STATIC
  bench.cpp           # measurement of one configuration, tables, charts, uvc bench --paper
  bench_sweep.cpp     # uvc bench [input]: the sweep and the peers on the same vectors
  bench_peers.cpp     # the peers: meshoptimizer, Draco, zfp, LZ4, zstd
  bench_stability.cpp # uvc bench --stability: where each method breaks
  commands.cpp
  error_stats.cpp)
target_include_directories(uvc_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(uvc_cli PUBLIC uvc::uvc uvc_convert PRIVATE uvc_datagen_lib nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX uvc_warnings)

# The stability sweep measures the library's internals (the closed-form spherical Fibonacci
# inverse, the windows and the mapping) against exact references: private include path only.
get_target_property(UVC_CLI_GLM_INCLUDE glm::glm INTERFACE_INCLUDE_DIRECTORIES)
set_source_files_properties(bench_stability.cpp bench_peers.cpp PROPERTIES INCLUDE_DIRECTORIES "${PROJECT_SOURCE_DIR}/libuvc/src")
target_include_directories(uvc_cli SYSTEM PRIVATE ${UVC_CLI_GLM_INCLUDE})

# ---- the benchmark's peers: each is optional; a missing one is reported by uvc bench ----------
find_package(PkgConfig QUIET)
set(UVC_BENCH_PEERS "")

find_package(meshoptimizer CONFIG QUIET)
if(TARGET meshoptimizer::meshoptimizer)
  target_link_libraries(uvc_cli PRIVATE meshoptimizer::meshoptimizer)
  target_compile_definitions(uvc_cli PRIVATE UVC_BENCH_MESHOPT=1)
  list(APPEND UVC_BENCH_PEERS meshoptimizer)
endif()

find_package(draco CONFIG QUIET)
if(TARGET draco::draco)
  target_link_libraries(uvc_cli PRIVATE draco::draco)
  target_compile_definitions(uvc_cli PRIVATE UVC_BENCH_DRACO=1)
  list(APPEND UVC_BENCH_PEERS draco)
endif()

find_package(zfp CONFIG QUIET)  # its config needs the C language (enabled by the root project)
if(TARGET zfp::zfp)
  target_link_libraries(uvc_cli PRIVATE zfp::zfp)
  target_compile_definitions(uvc_cli PRIVATE UVC_BENCH_ZFP=1)
  list(APPEND UVC_BENCH_PEERS zfp)
endif()

# A lossless peer by pkg-config, else by its header and library; defines UVC_BENCH_<NAME>.
function(uvc_bench_lossless_peer name module header library)
  string(TOUPPER ${name} upper)
  if(PKG_CONFIG_FOUND)
    pkg_check_modules(UVC_${upper} QUIET IMPORTED_TARGET ${module})
  endif()
  if(TARGET PkgConfig::UVC_${upper})
    target_link_libraries(uvc_cli PRIVATE PkgConfig::UVC_${upper})
  else()
    find_path(UVC_${upper}_INCLUDE ${header})
    find_library(UVC_${upper}_LIBRARY ${library})
    if(NOT UVC_${upper}_INCLUDE OR NOT UVC_${upper}_LIBRARY)
      return()
    endif()
    target_include_directories(uvc_cli SYSTEM PRIVATE ${UVC_${upper}_INCLUDE})
    target_link_libraries(uvc_cli PRIVATE ${UVC_${upper}_LIBRARY})
  endif()
  target_compile_definitions(uvc_cli PRIVATE UVC_BENCH_${upper}=1)
  set(UVC_BENCH_PEERS ${UVC_BENCH_PEERS} ${name} PARENT_SCOPE)
endfunction()
uvc_bench_lossless_peer(lz4 liblz4 lz4.h lz4)
uvc_bench_lossless_peer(zstd libzstd zstd.h zstd)
message(STATUS "uvc bench peers found: ${UVC_BENCH_PEERS}")

# The chart script: found next to the sources in a build tree, in share/uvc once installed.
include(GNUInstallDirs)
target_compile_definitions(uvc_cli PRIVATE
  UVC_BENCH_CHARTS_SOURCE="${CMAKE_CURRENT_SOURCE_DIR}/bench_charts.py"
  UVC_BENCH_CHARTS_INSTALLED="${CMAKE_INSTALL_FULL_DATADIR}/uvc/bench_charts.py")
install(FILES bench_charts.py DESTINATION ${CMAKE_INSTALL_DATADIR}/uvc)

add_executable(uvc_tool main.cpp)
set_target_properties(uvc_tool PROPERTIES OUTPUT_NAME uvc)
target_link_libraries(uvc_tool PRIVATE uvc_cli CLI11::CLI11 uvc_warnings)
install(TARGETS uvc_tool RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
