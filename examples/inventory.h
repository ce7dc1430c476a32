#ifndef BELLMAN_EXAMPLES_INVENTORY_H_
#define BELLMAN_EXAMPLES_INVENTORY_H_

#include <vector>

#include "bellman/mdp/mdp.h"

namespace inventory {

// A shop that sells one product and may order more at the start of each day: a
// world of the example's own, built with bellman::MdpBuilder, no grid and no
// terminal state (the shop never closes, so gamma must stay below 1).
//
// State s = items in stock in the morning, 0 .. capacity. Action q = items
// ordered, 0 .. capacity; they arrive at once, and what does not fit on the
// shelf is not delivered (nor paid for), so every q > capacity - s is the
// order that fills the shelf. Demand d is drawn from `demand` (P(d) =
// demand[d]); min(stock, d) items are sold and the rest of the demand is lost.
//
// Reward of the day: price x sold - unit_cost x delivered - order_cost (when
// anything is delivered) - holding_cost x items left for the next morning.
struct Settings {
  int capacity = 12;
  std::vector<double> demand = {0.1, 0.2, 0.3, 0.2, 0.1, 0.1};  // d = 0 .. 5
  double price = 8.0;
  double unit_cost = 4.0;
  double order_cost = 6.0;
  double holding_cost = 1.0;
};

bellman::Mdp Build(const Settings& settings);

}  // namespace inventory

#endif  // BELLMAN_EXAMPLES_INVENTORY_H_
