// The Ipopt TNLP of the OCP in ocp.hpp (internal to vlrr_nmpc; exposed for the derivative
// tests). Callbacks are allocation-free: every buffer is sized in configure().
#pragma once

#include <IpTNLP.hpp>

#include <array>
#include <vector>

#include "participants/lib/nmpc/ocp.hpp"

namespace vlrr::nmpc {

class OcpNlp : public Ipopt::TNLP {
 public:
  using Index = Ipopt::Index;
  using Number = Ipopt::Number;

  OcpNlp(const OcpParams& ocp, const SolverParams& solver, const models::VehicleParams& vehicle);

  // Structure: obstacles and arena (sizes every buffer).
  void configure(const OcpWorld& world);
  // Data of the next solve.
  void set_measured_state(const models::State& x0) { x_meas_ = x0; }
  void set_reference(const Reference& ref);
  // Starting point (primal n; duals n, n, m) for the next solve; have_duals false: primal only.
  std::vector<double>& init_z() { return z_init_; }
  std::vector<double>& init_zl() { return zl_init_; }
  std::vector<double>& init_zu() { return zu_init_; }
  std::vector<double>& init_lambda() { return lam_init_; }
  void set_have_duals(bool v) { have_duals_ = v; }
  // Time cap: intermediate_callback stops Ipopt (User_Requested_Stop) once the clock
  // (thread CPU time or steady clock, seconds) passes deadline_s.
  void set_deadline(double deadline_s, bool wall) {
    deadline_s_ = deadline_s;
    wall_clock_ = wall;
    capped_ = false;
  }
  bool capped() const { return capped_; }
  static double now_s(bool wall);

  // Layout.
  int N() const { return N_; }
  int n() const { return n_; }
  int m() const { return m_; }
  int nnz_jac() const { return nnz_jac_; }
  int nnz_hess() const { return nnz_h_; }
  static constexpr int kStage = models::kNz;
  static int xi(int k) { return kStage * k; }
  static int ui(int k) { return kStage * k + models::kNx; }
  int dyn_row(int k) const { return row_dyn0_ + models::kNx * k; }
  int keep_out_rows() const { return m_ - row_ko0_; }

  // Result of the last solve (finalize_solution).
  const std::vector<double>& z() const { return z_sol_; }
  const std::vector<double>& zl() const { return zl_sol_; }
  const std::vector<double>& zu() const { return zu_sol_; }
  const std::vector<double>& lambda() const { return lam_sol_; }
  double objective() const { return obj_sol_; }
  double max_violation() const { return viol_sol_; }
  bool finalized() const { return finalized_; }
  void clear_finalized() { finalized_ = false; }
  // Bounds as Ipopt gets them (for tests and the violation measure).
  void bounds(std::vector<double>& xl, std::vector<double>& xu, std::vector<double>& gl, std::vector<double>& gu);

  // Ipopt::TNLP
  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag, IndexStyleEnum& index_style) override;
  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l, Number* g_u) override;
  bool get_starting_point(Index n, bool init_x, Number* x, bool init_z, Number* z_L, Number* z_U, Index m,
                          bool init_lambda, Number* lambda) override;
  bool eval_f(Index n, const Number* x, bool new_x, Number& obj_value) override;
  bool eval_grad_f(Index n, const Number* x, bool new_x, Number* grad_f) override;
  bool eval_g(Index n, const Number* x, bool new_x, Index m, Number* g) override;
  bool eval_jac_g(Index n, const Number* x, bool new_x, Index m, Index nele_jac, Index* iRow, Index* jCol,
                  Number* values) override;
  bool eval_h(Index n, const Number* x, bool new_x, Number obj_factor, Index m, const Number* lambda,
              bool new_lambda, Index nele_hess, Index* iRow, Index* jCol, Number* values) override;
  bool intermediate_callback(Ipopt::AlgorithmMode mode, Index iter, Number obj_value, Number inf_pr, Number inf_du,
                             Number mu, Number d_norm, Number regularization_size, Number alpha_du, Number alpha_pr,
                             Index ls_trials, const Ipopt::IpoptData* ip_data,
                             Ipopt::IpoptCalculatedQuantities* ip_cq) override;
  void finalize_solution(Ipopt::SolverReturn status, Index n, const Number* x, const Number* z_L,
                         const Number* z_U, Index m, const Number* g, const Number* lambda, Number obj_value,
                         const Ipopt::IpoptData* ip_data, Ipopt::IpoptCalculatedQuantities* ip_cq) override;

 private:
  void node_weights(int k, std::array<double, models::kNx>& w) const;
  double node_cost(int k, const double* xk, double* grad) const;  // grad may be null; adds
  void node_cost_hessian(int k, const double* xk, double sigma, double* values) const;

  const OcpParams& ocp_;
  const SolverParams& solver_;
  models::VehicleParams vp_;
  int N_ = 0, n_ = 0, m_ = 0, nnz_jac_ = 0, nnz_h_ = 0;
  int row_dyn0_ = 0, row_ko0_ = 0;
  bool equality_x0_ = false;
  bool hess_exact_ = true, hess_none_ = false;
  // World.
  std::vector<std::array<double, 3>> obstacles_;  // x, y, keep-out radius² (vehicle radius and margin in)
  Eigen::Vector3d p_lo_{0, 0, 0}, p_hi_{0, 0, 0};
  double floor_z_ = 0.0;  // [m] the arena's floor (the climb bound never goes below it)
  int ko_first_ = 1;
  double chord_c2_ = 0.0;  // (keep_out_chord_factor·dt)²; 0: the keep-out rows see positions only
  // Data.
  models::State x_meas_ = models::hover_state();
  models::Input u_hover_ = models::Input::Zero();
  Reference ref_;
  // Interval k's input reference: the trajectory's, else hover.
  const models::Input& input_ref(int k) const {
    return ref_.u.empty() ? u_hover_ : ref_.u[static_cast<std::size_t>(k)];
  }
  // Sparsity: [A B] entries of a stage (row, col within the 13×17 block), Hessian entries
  // of a stage block (lower triangle) and of the terminal block, and their positions.
  std::vector<std::array<int, 2>> ab_;
  std::vector<std::array<int, 2>> hs_;
  std::vector<std::array<int, 2>> ht_;
  std::array<std::array<int, kStage>, kStage> hs_at_{};  // position of (r, c), r >= c, in hs_; −1 if none
  std::array<std::array<int, models::kNx>, models::kNx> ht_at_{};
  int jac_dyn0_ = 0, jac_ko0_ = 0;  // first Jacobian entry of the dynamics and keep-out rows
  // Warm start and result.
  std::vector<double> z_init_, zl_init_, zu_init_, lam_init_;
  bool have_duals_ = false;
  std::vector<double> z_sol_, zl_sol_, zu_sol_, lam_sol_;
  double obj_sol_ = 0.0, viol_sol_ = 0.0;
  bool finalized_ = false;
  double deadline_s_ = 1e300;
  bool wall_clock_ = false, capped_ = false;
  std::vector<double> xl_, xu_, gl_, gu_;
};

}  // namespace vlrr::nmpc
