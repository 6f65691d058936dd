# A consumer project of an installed emgyro: find_package(emgyro) -> emgyro::core.
cmake_minimum_required(VERSION 3.18)
project(emgyro_consumer C)
find_package(emgyro REQUIRED)
add_executable(consumer consumer.c)
target_link_libraries(consumer PRIVATE emgyro::core)
