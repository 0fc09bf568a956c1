# A tiny outside project that links an installed shoal through find_package.
cmake_minimum_required(VERSION 3.25)
project(shoal_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(shoal REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE shoal::envs)
