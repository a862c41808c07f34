# A downstream project: finds an installed camproj and links it.
cmake_minimum_required(VERSION 3.20)
project(camproj_consumer C)
find_package(camproj REQUIRED)
add_executable(consumer_shared consumer.c)
target_link_libraries(consumer_shared PRIVATE camproj::camproj)
add_executable(consumer_static consumer.c)
target_link_libraries(consumer_static PRIVATE camproj::camproj_static)
