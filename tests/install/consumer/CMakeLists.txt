# A C++-only project, as most are: find_package(vehaero) must not need the C language.
cmake_minimum_required(VERSION 3.20)
project(vehaero_consumer LANGUAGES CXX)
find_package(vehaero 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE vehaero::vehaero)
