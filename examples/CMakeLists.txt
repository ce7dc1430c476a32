# Programs that use Bellman the way another project does: built against the
# installed package alone.
#
#   cmake --install build --prefix /opt/bellman          # in Bellman's tree
#   cmake -S examples -B build-examples -DCMAKE_PREFIX_PATH=/opt/bellman
#   cmake --build build-examples
#
# planning_only/ is a separate project that links Bellman::planning alone.
cmake_minimum_required(VERSION 3.25)
project(BellmanExamples LANGUAGES CXX)

find_package(Bellman 0.1 REQUIRED)

# A world of the examples' own, which the programs share.
add_library(inventory STATIC inventory.cc)
target_link_libraries(inventory PUBLIC Bellman::mdp)

# Every planner and every LP backend on the inventory world, checked against
# each other.
add_executable(solve_inventory solve_inventory.cc every_planner.cc)
target_link_libraries(solve_inventory PRIVATE inventory Bellman::bellman)

# Inverse RL on FrozenLake 8x8, on every LP backend.
add_executable(irl_lake irl_lake.cc)
target_link_libraries(irl_lake PRIVATE Bellman::bellman)

# Fitted TD and LSTD on the inventory world.
add_executable(td_inventory td_inventory.cc)
target_link_libraries(td_inventory PRIVATE inventory Bellman::bellman)
