bellman_module(worlds DEPS bellman::mdp PRIVATE_DEPS nlohmann_json::nlohmann_json
               TEST_DEPS bellman::testing nlohmann_json::nlohmann_json)
