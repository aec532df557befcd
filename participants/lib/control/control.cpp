#include "participants/lib/control/control.hpp"

#include <algorithm>
#include <limits>
#include <numeric>

namespace vlrr::control {

double tour_length(const Eigen::Vector3d& start_W, const std::vector<Eigen::Vector3d>& targets_W,
                   const std::vector<int>& order) {
  double len = 0.0;
  Eigen::Vector3d at = start_W;
  for (int i : order) {
    len += (targets_W[static_cast<std::size_t>(i)] - at).norm();
    at = targets_W[static_cast<std::size_t>(i)];
  }
  return len;
}

std::vector<int> shortest_order(const Eigen::Vector3d& start_W, const std::vector<Eigen::Vector3d>& targets_W) {
  const int n = static_cast<int>(targets_W.size());
  std::vector<int> order(static_cast<std::size_t>(n));
  std::iota(order.begin(), order.end(), 0);
  if (n <= 1) return order;
  if (n <= 8) {  // exact: at most 40320 tours
    std::vector<int> best = order;
    double best_len = tour_length(start_W, targets_W, order);
    while (std::next_permutation(order.begin(), order.end())) {
      const double l = tour_length(start_W, targets_W, order);
      if (l < best_len - 1e-12) best_len = l, best = order;
    }
    return best;
  }
  // nearest neighbour, then 2-opt until no reversal shortens the tour
  std::vector<bool> used(static_cast<std::size_t>(n), false);
  Eigen::Vector3d at = start_W;
  for (int k = 0; k < n; ++k) {
    int pick = -1;
    double d_best = std::numeric_limits<double>::infinity();
    for (int i = 0; i < n; ++i) {
      if (used[static_cast<std::size_t>(i)]) continue;
      const double d = (targets_W[static_cast<std::size_t>(i)] - at).norm();
      if (d < d_best) d_best = d, pick = i;
    }
    used[static_cast<std::size_t>(pick)] = true;
    order[static_cast<std::size_t>(k)] = pick;
    at = targets_W[static_cast<std::size_t>(pick)];
  }
  for (bool improved = true; improved;) {
    improved = false;
    for (int i = 0; i < n - 1; ++i)
      for (int j = i + 1; j < n; ++j) {
        std::vector<int> cand = order;
        std::reverse(cand.begin() + i, cand.begin() + j + 1);
        if (tour_length(start_W, targets_W, cand) < tour_length(start_W, targets_W, order) - 1e-12) {
          order = cand;
          improved = true;
        }
      }
  }
  return order;
}

void TargetSequencer::set_mission(const std::vector<Eigen::Vector3d>& targets_W, const Eigen::Vector3d& start_W) {
  order_.resize(targets_W.size());
  std::iota(order_.begin(), order_.end(), 0);
  if (params_.order == "shortest") order_ = shortest_order(start_W, targets_W);
  ordered_.clear();
  for (int i : order_) ordered_.push_back(targets_W[static_cast<std::size_t>(i)]);
  reached_ = 0;
}

bool TargetSequencer::update(const Eigen::Vector3d& p_W) {
  bool advanced = false;
  while (reached_ < total() && (ordered_[static_cast<std::size_t>(reached_)] - p_W).norm() <= params_.acceptance_radius_m) {
    ++reached_;
    advanced = true;
  }
  return advanced;
}

const Eigen::Vector3d* TargetSequencer::current() const {
  if (ordered_.empty()) return nullptr;
  return &ordered_[static_cast<std::size_t>(std::min(reached_, total() - 1))];
}

const Eigen::Vector3d* TargetSequencer::next() const {
  const int i = std::min(reached_, total() - 1) + 1;
  if (ordered_.empty() || i >= total()) return nullptr;
  return &ordered_[static_cast<std::size_t>(i)];
}

int TargetSequencer::current_index() const {
  if (ordered_.empty()) return -1;
  return order_[static_cast<std::size_t>(std::min(reached_, total() - 1))];
}

}  // namespace vlrr::control
