#include "inventory.h"

#include <algorithm>
#include <string>

#include "bellman/mdp/mdp_builder.h"

namespace inventory {

bellman::Mdp Build(const Settings& settings) {
  const int states = settings.capacity + 1;
  const int actions = settings.capacity + 1;
  bellman::MdpBuilder builder(states, actions);
  builder.SetContext("inventory");
  // Outcomes in the builder's row order (action-major), which it stores
  // without a copy.
  for (int q = 0; q < actions; ++q) {
    for (int s = 0; s < states; ++s) {
      const int delivered = std::min(q, settings.capacity - s);
      const int stock = s + delivered;
      const double paid = settings.unit_cost * delivered +
                          (delivered > 0 ? settings.order_cost : 0.0);
      for (int d = 0; d < static_cast<int>(settings.demand.size()); ++d) {
        const int sold = std::min(stock, d);
        const int left = stock - sold;
        // Demands above the stock all end in an empty shelf: the builder
        // merges those outcomes into one.
        builder.AddTransition(
            s, q, left, settings.demand[d],
            settings.price * sold - paid - settings.holding_cost * left);
      }
    }
  }
  std::vector<std::string> state_names;
  std::vector<std::string> action_names;
  for (int s = 0; s < states; ++s)
    state_names.push_back(std::to_string(s) + " in stock");
  for (int q = 0; q < actions; ++q)
    action_names.push_back("order " + std::to_string(q));
  builder.SetStateNames(std::move(state_names));
  builder.SetActionNames(std::move(action_names));
  builder.SetStartState(0);
  return std::move(builder).Build();
}

}  // namespace inventory
