# A consumer of an installed etopt: find_package(etopt) + etopt::etopt, nothing else.
cmake_minimum_required(VERSION 3.16)
project(etopt_embedding_example LANGUAGES CXX)

find_package(etopt 0.1 REQUIRED)

add_executable(embedding_example main.cpp)
target_link_libraries(embedding_example PRIVATE etopt::etopt)
