# A separate project that finds an installed QuadStack and links it.
cmake_minimum_required(VERSION 3.25)
project(QuadStackConsumer LANGUAGES CXX)
find_package(QuadStack 1.0 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE QuadStack::qs QuadStack::geo)
