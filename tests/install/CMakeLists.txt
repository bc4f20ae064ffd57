# A consumer of the installed package, as an asset pipeline would be.
cmake_minimum_required(VERSION 3.20)
project(uvc_consumer LANGUAGES CXX)
find_package(uvc 0.1 REQUIRED CONFIG)
add_executable(example example.cpp)
target_link_libraries(example PRIVATE uvc::uvc)
# The converters, in a package built with them (tests/cli/install.sh asks for them then).
option(UVC_CONSUMER_CONVERT "Build the uvc::convert example" OFF)
if(UVC_CONSUMER_CONVERT)
  find_package(uvc 0.1 REQUIRED CONFIG COMPONENTS convert)
  set(CMAKE_CXX_STANDARD 17)
  add_executable(convert_example convert_example.cpp)
  target_link_libraries(convert_example PRIVATE uvc::convert)
endif()
