# A project of its own that uses the installed library (Package.FindPackageConsumer).
cmake_minimum_required(VERSION 3.25)
project(targetkit_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(targetkit 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE targetkit::targetkit)
