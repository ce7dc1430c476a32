bellman_module(worlds PACKAGE DEPS bellman::mdp
               PRIVATE_DEPS $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>
               TEST_DEPS bellman::testing nlohmann_json::nlohmann_json)
