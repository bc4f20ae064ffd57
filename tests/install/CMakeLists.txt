# A consumer of the installed package, as an asset pipeline would be.
cmake_minimum_required(VERSION 3.20)
project(uvc_consumer LANGUAGES CXX)
find_package(uvc 0.1 REQUIRED CONFIG)
add_executable(example example.cpp)
target_link_libraries(example PRIVATE uvc::uvc)
